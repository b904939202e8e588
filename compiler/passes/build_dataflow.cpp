// build-dataflow: lowers the implemented law L_impl to the dataflow IR.
//
// Requires: every coefficient of `implemented` is dyadic (implementCoefficients guarantees it).
// Guarantees: the IR computes L_impl up to the trunc ops it inserts (after stages, after
// products, at the outputs); each monomial is built once, by the split into two already-built
// factors of the least depth, so x^2 y and x^3 share x^2, and outputs share products.
//
// Transformations:
//   input i        -> sat(input_i, ceil(lo 2^F), floor(hi 2^F))
//   function f(a)  -> approx(a', V[i] + trunc(D[i] * t)) with a' = trunc(a, G), i = a's segment,
//                     t its offset (lookup, lowbits; function_table.h has the bound)
//                     (the table may read |a'| or |a'| folded about pi/2: tableInput)
//   sin/cos(a)     -> or approx(a', trunc(y_n or x_n)) of the shift-add CORDIC (cordic.h), one
//                     for both functions of one argument: csign, add/sub, shift, trunc
//   stage s        -> trunc(sum_j cmul(x_j, a_j) + const a_0, G)
//   monomial m     -> trunc(mul(m1, m2), G) with m = m1 m2, memoised
//   Horner step    -> trunc(mul(v, trunc(Q, G)), G) for v * Q with Q not constant; cmul(v, c) else
//   output o       -> sat(trunc(sum_t cmul(m_t, c_t) + sum_j steps_j, F_o), qlo, qhi)
// The factoring (planFactoring: the exhaustive optimum for small laws, else flat products or
// greedy multivariate Horner) is chosen for the whole law by its multiply count, then depth.
#include "compiler/passes/cordic.h"
#include "compiler/passes/factor.h"
#include "compiler/passes/function_table.h"
#include "compiler/passes/passes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>

namespace shiftlaw::passes {

using namespace ir;

namespace {

struct Dyadic {
  int64_t mantissa;
  int exponent;
};

Dyadic toDyadic(const mpq_class& c) {
  SHIFTLAW_ASSERT(isDyadic(c), "non-dyadic coefficient reached build-dataflow");
  mpz_class num = c.get_num();
  int exponent = -static_cast<int>(mpz_sizeinbase(c.get_den().get_mpz_t(), 2) - 1);
  if (c.get_den() == 1 && num != 0) {
    unsigned long tz = mpz_scan1(num.get_mpz_t(), 0);
    num >>= tz;
    exponent += static_cast<int>(tz);
  }
  if (!num.fits_slong_p())
    userError(nullptr, {}, "E-limit",
              fmt::format("coefficient {} needs more than 63 bits of mantissa", exactText(c)));
  return {num.get_si(), exponent};
}

int64_t ceilScaled(const mpq_class& v, int frac) {
  mpq_class s = v * pow2(frac);
  mpz_class q;
  mpz_cdiv_q(q.get_mpz_t(), s.get_num().get_mpz_t(), s.get_den().get_mpz_t());
  return q.get_si();
}

int64_t floorScaled(const mpq_class& v, int frac) {
  mpq_class s = v * pow2(frac);
  mpz_class q;
  mpz_fdiv_q(q.get_mpz_t(), s.get_num().get_mpz_t(), s.get_den().get_mpz_t());
  return q.get_si();
}

class DataflowBuilder {
public:
  /// `cordicFor` (auto): which functions are CORDICs; empty: none.
  DataflowBuilder(const Law& law, const BuildOptions& options, std::vector<bool> cordicFor = {})
      : law_(law), opt_(options), b_(m_), names_(law.varIdents()), cordicFor_(std::move(cordicFor)),
        tableBlocks_(law.functions.size(), 0) {}

  /// The 4-Kbit blocks each function's tables take (0 for a CORDIC), after run().
  const std::vector<int>& tableBlocks() const { return tableBlocks_; }

  Module run() {
    m_.top = opt_.top;
    for (size_t i = 0; i < law_.inputs.size(); ++i)
      m_.inputs.push_back(port(law_.inputs[i], opt_.inputFormats[i]));
    for (size_t o = 0; o < law_.outputs.size(); ++o)
      m_.outputs.push_back(port(law_.outputs[o].signal, opt_.outputFormats[o]));
    // Every variable is a product of degree one that already exists.
    auto addVar = [&](ValueId v) {
      Monomial m(law_.numVars(), 0);
      m[vars_.size()] = 1;
      products_[m] = {v, 0};
      vars_.push_back(v);
    };
    for (size_t i = 0; i < law_.inputs.size(); ++i)
      addVar(input(i));
    for (size_t k = 0; k < law_.functions.size(); ++k)
      addVar(buildFunction(k));
    for (const auto& stage : law_.stages)
      addVar(buildStage(stage));
    plan_ = opt_.plan ? opt_.plan
                      : std::make_shared<const FactoringPlan>(
                            planFactoring(law_, opt_.factoring, opt_.exactBudget));
    // The planned product DAG first, smaller degrees first, so each member finds its factors.
    std::vector<Monomial> dag(plan_->productDag.begin(), plan_->productDag.end());
    std::sort(dag.begin(), dag.end(), MonomialOrder{});
    for (const Monomial& m : dag)
      product(m);
    for (size_t o = 0; o < law_.outputs.size(); ++o)
      buildOutput(o);
    return std::move(m_);
  }

private:
  static Port port(const Signal& s, FixFormat f) {
    return {s.name, f, toDouble(s.lo), toDouble(s.hi), s.lo, s.hi};
  }

  ValueId input(size_t i) {
    const FixFormat& f = opt_.inputFormats[i];
    const Signal& s = law_.inputs[i];
    ValueId in = b_.input(static_cast<int>(i), {f.width, f.frac}, s.name);
    int64_t lo = ceilScaled(s.lo, f.frac), hi = floorScaled(s.hi, f.frac);
    int64_t portLo = -(int64_t(1) << (f.width - 1)), portHi = (int64_t(1) << (f.width - 1)) - 1;
    if (lo <= portLo && hi >= portHi) return in;
    // An out-of-range sample (a sensor glitch) must never wrap inside the datapath.
    return b_.sat(in, std::max(lo, portLo), std::min(hi, portHi), f.width, s.name + "_in");
  }

  ValueId scaled(ValueId v, const mpq_class& c, const std::string& name) {
    if (c == 1) return v;
    if (c == -1) return b_.neg(v, name);
    Dyadic d = toDyadic(c);
    return b_.cmul(v, d.mantissa, d.exponent, name);
  }

  ValueId constant(const mpq_class& c, const std::string& name) {
    Dyadic d = toDyadic(c);
    if (d.exponent >= 0) {
      if (d.exponent > 62 || std::abs(d.mantissa) > (INT64_MAX >> d.exponent))
        userError(nullptr, {}, "E-limit", fmt::format("constant {} is too large", exactText(c)));
      return b_.constant(d.mantissa << d.exponent, 0, name);
    }
    return b_.constant(d.mantissa, -d.exponent, name);
  }

  ValueId sum(const std::vector<ValueId>& terms, const std::string& name) {
    if (terms.empty()) return b_.constant(0, 0, name);
    ValueId acc = terms[0];
    for (size_t i = 1; i < terms.size(); ++i)
      acc = b_.add(acc, terms[i], name);
    return acc;
  }

  ValueId buildStage(const Stage& stage) {
    std::vector<ValueId> terms;
    for (const auto& [m, c] : stage.affine.terms()) {
      if (degree(m) == 0) {
        terms.push_back(constant(c, stage.name + "_offset"));
        continue;
      }
      size_t var = static_cast<size_t>(std::find(m.begin(), m.end(), 1) - m.begin());
      terms.push_back(scaled(vars_[var], c, stage.name + "_" + names_[var]));
    }
    ValueId s = sum(terms, stage.name + "_acc");
    return roundInternal(s, stage.name);
  }

  /// f(argument) by the table of planFunctionTable, labelled by an approx op that carries the
  /// table's proven bound. The table spans exactly the codes the argument can take (the range
  /// analysis of the datapath built so far), so no reachable argument falls outside it.
  ValueId buildFunction(size_t k) {
    const FunctionUse& f = law_.functions[k];
    const std::string& id = f.ident;
    std::vector<ValueId> terms;
    for (const auto& [m, c] : f.argument.terms()) {
      if (degree(m) == 0) {
        terms.push_back(constant(c, id + "_offset"));
        continue;
      }
      Monomial wide(law_.numVars(), 0);
      std::copy(m.begin(), m.end(), wide.begin());
      terms.push_back(scaled(product(wide).value, c, id + "_" + productName(wide)));
    }
    ValueId arg = roundInternal(sum(terms, id + "_acc"), id + "_arg");
    IntRange r = rangeAnalysis(m_)[arg.index];
    int argFrac = b_.op(arg).type.frac, outFrac = std::max(opt_.internalFrac, 1);
    auto lo = static_cast<int64_t>(r.lo), hi = static_cast<int64_t>(r.hi);
    TableInput in = tableInput(f, arg, lo, hi, argFrac, outFrac);
    const FunctionTablePlan& plan = in.plan;
    bool trig = f.function != MathFunction::Tanh;
    int blocks = romBlocks4K(plan.value.size(), bitsFor(plan.value));
    if (!plan.slope.empty()) blocks += romBlocks4K(plan.slope.size(), bitsFor(plan.slope));
    if (trig && useCordic(arg, k)) {
      const Cordic& c = cordic(arg, lo, hi, argFrac, outFrac);
      return b_.approx(arg, f.function == MathFunction::Sin ? c.sin : c.cos,
                       static_cast<int>(f.function), c.boundUnits, id);
    }
    tableBlocks_[k] = blocks;
    int s = plan.segmentBits, frac = in.frac;
    ValueId segment = b_.trunc(in.index, frac - s, 0, id + "_seg");
    int indexFrac = frac - s;
    ValueId value = b_.lookup(segment, table(id + "_value", plan.addrBits, indexFrac, plan.value),
                              outFrac, id + "_v");
    ValueId result = value;
    if (s > 0) {
      ValueId offset = b_.lowBits(in.index, s, frac, id + "_t");
      ValueId slope = b_.lookup(segment, table(id + "_slope", plan.addrBits, indexFrac, plan.slope),
                                outFrac, id + "_d");
      ValueId step = b_.shift(b_.mul(slope, offset, id + "_dt"), frac - s, id + "_dt_s");
      ValueId rounded = b_.trunc(step, outFrac, int64_t(1) << (s - 1), id + "_step");
      result = b_.add(value, rounded, id + "_interp");
    }
    if (in.sign.valid()) result = b_.csign(result, in.sign, id + "_signed");
    double bound = std::nextafter(plan.bound + in.foldError, INFINITY);
    return b_.approx(arg, result, static_cast<int>(f.function), approxUnits(bound, outFrac, f.name),
                     id);
  }

  /// An approx op's bound in its units (ir.h), rounded up. A bound too coarse for 64 bits at
  /// this precision is a width limit like any other: the precision search then tries a
  /// smaller internal precision, where the same bound takes fewer units.
  static int64_t approxUnits(double bound, int outFrac, const std::string& what) {
    double units = std::ceil(std::ldexp(bound, outFrac + kApproxGuardBits));
    if (!(units < 0x1p62))
      userError(nullptr, {}, "E-width",
                fmt::format("the error bound of {} ({:.3g}) needs more than 62 bits at {} fraction "
                            "bits",
                            what, bound, outFrac));
    return static_cast<int64_t>(units);
  }

  /// What a table reads: the argument, or a fold of it by the function's symmetry, and the
  /// value whose sign the table's result takes (invalid: none).
  struct TableInput {
    ValueId index;
    int frac;
    ValueId sign;
    double foldError; ///< added to the table's bound
    FunctionTablePlan plan;
  };

  /// The smallest table (fewest entries, then the smallest bound) among: the argument as it is;
  /// its magnitude |x| (half-wave: sin and tanh are odd, cos is even); and for sin and cos, the
  /// magnitude folded about pi/2, r = H - |H - |x|| (quarter-wave: sin(x) = sin(pi - x), cos(x)
  /// = -cos(pi - x)). H is pi/2 rounded at frac F' = max(argFrac, outFrac + 5) bits, so the fold
  /// is exact integer arithmetic and 2H misses pi by at most 2^-F' (sup|f'| = 1: f moves as
  /// much). Ops of a fold not chosen are left for dce.
  TableInput tableInput(const FunctionUse& f, ValueId arg, int64_t lo, int64_t hi, int argFrac,
                        int outFrac) {
    const std::string& id = f.ident;
    auto plan = [&](ValueId v, int frac) {
      IntRange r = rangeAnalysis(m_)[v.index];
      return planFunctionTable(f.function, static_cast<int64_t>(r.lo), static_cast<int64_t>(r.hi),
                               frac, outFrac, opt_.maxTableAddrBits);
    };
    TableInput best{arg,
                    argFrac,
                    {},
                    0,
                    planFunctionTable(f.function, lo, hi, argFrac, outFrac, opt_.maxTableAddrBits)};
    auto better = [&](const TableInput& c) {
      if (c.plan.value.size() != best.plan.value.size())
        return c.plan.value.size() < best.plan.value.size();
      return c.plan.bound + c.foldError < best.plan.bound + best.foldError;
    };
    bool odd = f.function != MathFunction::Cos;
    ValueId magnitude = arg, oddSign;
    if (lo < 0 && hi > 0) {
      magnitude = b_.csign(arg, arg, id + "_abs");
      if (odd) oddSign = arg;
      TableInput half{magnitude, argFrac, oddSign, 0, plan(magnitude, argFrac)};
      if (better(half)) best = std::move(half);
    }
    double widest = std::ldexp(static_cast<double>(std::max(-lo, hi)), -argFrac);
    int frac = std::max(argFrac, outFrac + 5);
    if (f.function != MathFunction::Tanh && widest > std::numbers::pi / 2 && frac <= 56) {
      ValueId h = b_.constant(roundedHalfPi(frac), frac, id + "_half_pi");
      ValueId fromTop = b_.sub(h, magnitude, id + "_from_top"); // H - |x|: < 0 past pi/2
      ValueId folded = b_.sub(h, b_.csign(fromTop, fromTop, id + "_beyond"), id + "_folded");
      ValueId sign = odd ? oddSign : fromTop;
      TableInput quarter{folded, frac, sign, std::ldexp(1.0, -frac), plan(folded, frac)};
      if (better(quarter)) best = std::move(quarter);
    }
    if (f.function != MathFunction::Tanh && widest > std::numbers::pi && outFrac <= 48) {
      TableInput turns = turnsInput(f, arg, widest, outFrac);
      if (better(turns)) best = std::move(turns);
    }
    if (f.function == MathFunction::Tanh) {
      // tanh(x) is within 2 e^(-2x) of 1 for x > 0, so beyond X = (outFrac + 3) ln 2 / 2 the
      // table's last entry is good to 2^-(outFrac + 2): clamp |x| there and the table spans
      // [0, X] however wide the argument is.
      double x = (outFrac + 3) * std::numbers::ln2 / 2;
      int64_t clampAt = static_cast<int64_t>(std::ceil(std::ldexp(x, argFrac)));
      if (std::max(-lo, hi) > clampAt) {
        bool twoSided = lo < 0 && hi > 0; // then the clamp reads |x|
        int64_t satLo = twoSided ? 0 : std::clamp(lo, -clampAt, clampAt);
        int64_t satHi = twoSided ? clampAt : std::clamp(hi, -clampAt, clampAt);
        // A sat's bounds are codes at its operand's fraction, which later passes may move (the
        // argument's is the exact value's, not a rounding's): pin it with a trunc to argFrac,
        // made directly because the builder elides one that changes nothing now.
        ValueId pinned =
            b_.create({OpKind::Trunc, magnitude, {}, argFrac, 0, {0, argFrac}, id + "_at_frac"});
        ValueId clamped = b_.sat(pinned, satLo, satHi, 0, id + "_clamped");
        TableInput saturated{clamped, argFrac, oddSign, std::ldexp(1.0, -(outFrac + 2)),
                             plan(clamped, argFrac)};
        if (better(saturated)) best = std::move(saturated);
      }
    }
    return best;
  }

  /// sin and cos of an argument wider than a half turn, by the fraction of a turn it is. With c
  /// = round(2^e / (2 pi)), the argument a becomes y = a c 2^-e turns (off a / (2 pi) by at most
  /// |a| 2^-(e+1)), floored at T fraction bits, and t = y mod 1 is its fraction (its low bits:
  /// whole turns drop out for free). Then sin(2 pi t) = sin(2 pi w) with w = 1/2 - t in
  /// (-1/2, 1/2] (cos: t + 1/4 first), folded about a quarter turn like a radian argument
  /// about pi/2, but exactly: a quarter turn is a power of two. The table spans a quarter turn
  /// whatever the range; the reduction adds one constant multiply.
  TableInput turnsInput(const FunctionUse& f, ValueId arg, double widest, int outFrac) {
    const std::string& id = f.ident;
    // Each of the two reduction errors (in radians) within 2^-(outFrac + 4).
    int frac = outFrac + 7; // T: 2 pi 2^-T <= 2^-(outFrac + 4)
    int e = outFrac + 4 + static_cast<int>(std::ceil(std::log2(2 * std::numbers::pi * widest)));
    e = std::min(e, 62);
    int64_t c = roundedInverseTwoPi(e);
    double scaleError = 6.283185307179587 * widest * std::ldexp(1.0, -(e + 1)); // 2 pi rounded up
    ValueId turns = b_.trunc(b_.cmul(arg, c, -e, id + "_turns_exact"), frac, 0, id + "_turns");
    if (f.function == MathFunction::Cos)
      turns = b_.add(turns, b_.constant(int64_t(1) << (frac - 2), frac, id + "_quarter"),
                     id + "_turns_cos");
    ValueId t = b_.lowBits(turns, frac, frac, id + "_turn"); // [0, 1)
    ValueId w = b_.sub(b_.constant(int64_t(1) << (frac - 1), frac, id + "_half_turn"), t,
                       id + "_w"); // (-1/2, 1/2]
    ValueId magnitude = b_.csign(w, w, id + "_w_abs");
    ValueId q = b_.constant(int64_t(1) << (frac - 2), frac, id + "_quarter_turn");
    ValueId fromTop = b_.sub(q, magnitude, id + "_w_from_top");
    ValueId folded = b_.sub(q, b_.csign(fromTop, fromTop, id + "_w_beyond"), id + "_w_folded");
    IntRange r = rangeAnalysis(m_)[folded.index];
    double error =
        std::nextafter(scaleError + 6.283185307179587 * std::ldexp(1.0, -frac), INFINITY);
    return {folded, frac, w, error,
            planFunctionTable(MathFunction::Sin, static_cast<int64_t>(r.lo),
                              static_cast<int64_t>(r.hi), frac, outFrac, opt_.maxTableAddrBits,
                              TableArgument::Turns)};
  }

  /// Whether sin/cos number k (of argument `arg`) is a CORDIC: forced, or chosen by
  /// buildDataflow (auto); a CORDIC built for an argument serves its sin and its cos.
  bool useCordic(ValueId arg, size_t k) const {
    switch (opt_.functions) {
    case BuildOptions::Functions::Cordic:
      return true;
    case BuildOptions::Functions::Table:
      return false;
    case BuildOptions::Functions::Auto:
      break;
    }
    return cordics_.count(arg.index) || (k < cordicFor_.size() && cordicFor_[k]);
  }

  static int bitsFor(const std::vector<int64_t>& values) {
    auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    int bits = 1;
    while (bits < 64 && (*lo < -(int64_t(1) << (bits - 1)) || *hi >= (int64_t(1) << (bits - 1))))
      ++bits;
    return bits;
  }

  struct Cordic {
    ValueId cos, sin;
    int64_t boundUnits;
  };

  /// The CORDIC of cordic.h for sin and cos of `arg`, memoised. A component that is known to
  /// be zero is an invalid ValueId, so the start vector and the quarter turns cost no adders.
  const Cordic& cordic(ValueId arg, int64_t lo, int64_t hi, int argFrac, int outFrac) {
    if (auto it = cordics_.find(arg.index); it != cordics_.end()) return it->second;
    CordicPlan p = planCordic(lo, hi, argFrac, outFrac);
    const std::string id = "cordic_" + (b_.op(arg).name.empty() ? "arg" : b_.op(arg).name);
    int work = p.workFrac;
    ValueId z = arg, x = b_.constant(p.gain, work, id + "_gain"), y;
    auto turn = [&](ValueId zNow, int64_t c, const std::string& name) {
      return b_.sub(zNow, b_.csign(b_.constant(c, p.angleFrac, name + "_c"), zNow, name + "_dz"),
                    name);
    };
    // A quarter turn: (x, y) <- (-d y, d x). Negation folds into constants and selects.
    for (int k = 0; k < p.quarterTurns; ++k) {
      std::string name = fmt::format("{}_q{}", id, k);
      ValueId nx = y.valid() ? negated(b_.csign(y, z, name + "_x")) : ValueId{};
      ValueId ny = x.valid() ? b_.csign(x, z, name + "_y") : ValueId{};
      x = nx, y = ny;
      z = turn(z, p.quarter, name + "_z");
    }
    size_t n = p.angles.size();
    for (size_t i = 0; i < n; ++i) {
      std::string name = fmt::format("{}_r{}", id, i);
      auto shifted = [&](ValueId v, const char* what) {
        if (!v.valid() || i == 0) return v;
        return b_.trunc(b_.shift(v, -static_cast<int>(i)), work, 0, name + what);
      };
      ValueId dy = shifted(y, "_ys"), dx = shifted(x, "_xs");
      ValueId nx = x, ny = y;
      if (dy.valid()) {
        ValueId t = b_.csign(dy, z, name + "_dx");
        nx = x.valid() ? b_.sub(x, t, name + "_x") : negated(t);
      }
      if (dx.valid()) {
        ValueId t = b_.csign(dx, z, name + "_dy");
        ny = y.valid() ? b_.add(y, t, name + "_y") : t;
      }
      x = nx, y = ny;
      if (i + 1 < n) z = turn(z, p.angles[i], name + "_z");
    }
    SHIFTLAW_ASSERT(x.valid() && y.valid(), "a CORDIC component stayed zero");
    int64_t half = int64_t(1) << (work - outFrac - 1);
    Cordic c{b_.trunc(x, outFrac, half, id + "_cos"), b_.trunc(y, outFrac, half, id + "_sin"),
             approxUnits(p.bound, outFrac, "the CORDIC of " + b_.op(arg).name)};
    return cordics_.emplace(arg.index, c).first->second;
  }

  /// -v, by the constant's sign or a csign's operand when v is one of those (no adder).
  ValueId negated(ValueId v) {
    const Op& o = b_.op(v);
    if (o.kind == OpKind::Const) return b_.constant(-o.imm0, o.type.frac, o.name);
    if (o.kind == OpKind::CSign) return b_.csign(negated(o.a), o.b, o.name);
    return b_.neg(v);
  }

  int table(std::string name, int addrBits, int indexFrac, std::vector<int64_t> values) {
    m_.tables.push_back({std::move(name), addrBits, indexFrac, std::move(values)});
    return static_cast<int>(m_.tables.size() - 1);
  }

  ValueId roundInternal(ValueId v, const std::string& name) {
    if (b_.op(v).type.frac <= opt_.internalFrac) return v;
    return b_.trunc(v, opt_.internalFrac, 0, name);
  }

  std::string productName(const Monomial& m) const {
    std::string n;
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i] == 0) continue;
      if (!n.empty()) n += "_";
      n += names_[i];
      if (m[i] > 1) n += std::to_string(m[i]);
    }
    return n;
  }

  struct Built {
    ValueId value;
    int depth;
  };

  /// The value of monomial m (degree >= 1), memoised.
  Built product(const Monomial& m) {
    if (auto it = products_.find(m); it != products_.end()) return it->second;
    if (degree(m) == 1) {
      size_t var = static_cast<size_t>(std::find(m.begin(), m.end(), 1) - m.begin());
      return products_[m] = {vars_[var], 0};
    }
    // Prefer a split into two factors that already exist (sharing), least depth first.
    std::optional<std::pair<Monomial, Monomial>> best =
        bestExistingSplit(m, [&](const Monomial& f) {
          auto it = products_.find(f);
          return it == products_.end() ? -1 : it->second.depth;
        });
    if (!best) {
      // Nothing to share: split in half by degree, which keeps the depth logarithmic.
      Monomial half = lowerHalf(m);
      best = {half, quotient(m, half)};
    }
    Built a = product(best->first), b = product(best->second);
    std::string name = productName(m);
    ValueId p = roundInternal(b_.mul(a.value, b.value, name + "_full"), name);
    return products_[m] = {p, std::max(a.depth, b.depth) + 1};
  }

  bool constantOnly(const Factored& f) const {
    return f.steps.empty() && std::all_of(f.terms.begin(), f.terms.end(),
                                          [](const auto& t) { return degree(t.first) == 0; });
  }

  ValueId buildFactored(const Factored& f, const std::string& name) {
    std::vector<ValueId> terms;
    for (const auto& [m, c] : f.terms) {
      if (degree(m) == 0) {
        terms.push_back(constant(c, name + "_bias"));
        continue;
      }
      terms.push_back(scaled(product(m).value, c, name + "_" + productName(m)));
    }
    for (const auto& step : f.steps) {
      const std::string& var = names_[step.var];
      if (constantOnly(*step.inner)) {
        mpq_class c = 0;
        for (const auto& t : step.inner->terms)
          c += t.second;
        terms.push_back(scaled(vars_[step.var], c, name + "_" + var));
        continue;
      }
      std::string inner = name + "_h" + var; // the polynomial multiplied by `var`
      ValueId q = buildFactored(*step.inner, inner);
      if (opt_.roundMulOperands) q = roundInternal(q, inner);
      terms.push_back(
          roundInternal(b_.mul(vars_[step.var], q, inner + "_full"), inner + "_" + var));
    }
    return sum(terms, name + "_acc");
  }

  void buildOutput(size_t o) {
    const LawOutput& out = law_.outputs[o];
    const std::string& name = out.signal.name;
    ValueId acc = buildFactored(*plan_->outputs[o], name);
    const FixFormat& f = opt_.outputFormats[o];
    ValueId rounded = b_.trunc(acc, f.frac, 0, name + "_round");
    int64_t lo = ceilScaled(out.signal.lo, f.frac), hi = floorScaled(out.signal.hi, f.frac);
    ValueId clipped = b_.sat(rounded, lo, hi, f.width, name);
    b_.output(static_cast<int>(o), clipped);
  }

  const Law& law_;
  const BuildOptions& opt_;
  Module m_;
  Builder b_;
  std::vector<std::string> names_;
  std::vector<ValueId> vars_;
  std::map<Monomial, Built> products_;
  std::map<uint32_t, Cordic> cordics_; ///< by argument
  std::vector<bool> cordicFor_;
  std::vector<int> tableBlocks_;
  std::shared_ptr<const FactoringPlan> plan_;
};

} // namespace

Module buildDataflow(const Law& implemented, const BuildOptions& options) {
  const auto& functions = implemented.functions;
  DataflowBuilder tables(implemented, options);
  Module m = tables.run();
  if (options.functions != BuildOptions::Functions::Auto || options.blockRams < 0) return m;
  // Auto: all tables if they fit the part's block RAM. Else sin and cos move to CORDICs, the
  // largest tables first (tanh has no CORDIC), each CORDIC taking every sin and cos of its
  // argument, until the rest fit.
  std::vector<int> blocks = tables.tableBlocks();
  int total = 0;
  for (int b : blocks)
    total += b;
  if (total <= options.blockRams) return m;
  std::vector<size_t> order;
  for (size_t k = 0; k < functions.size(); ++k)
    if (functions[k].function != MathFunction::Tanh) order.push_back(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return blocks[a] > blocks[b]; });
  std::vector<bool> cordic(functions.size(), false);
  for (size_t k : order) {
    if (total <= options.blockRams) break;
    if (cordic[k]) continue;
    for (size_t j : order)
      if (!cordic[j] && functions[j].argument.terms() == functions[k].argument.terms()) {
        cordic[j] = true;
        total -= blocks[j];
      }
  }
  return DataflowBuilder(implemented, options, std::move(cordic)).run();
}

} // namespace shiftlaw::passes
