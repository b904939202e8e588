// error-analysis: a proof, by interval arithmetic, of how far each value is from its exact
// L_impl value. Every double operation is rounded outward, so the bounds are sound.
//
// For each value v: X(v) encloses its exact value (all truncs taken as identity) and E(v)
// encloses fixed(v) - exact(v), over every input vector in the box. Rules:
//   add/sub/neg: X and E combine linearly.        shift/cmul: scale by the constant.
//   mul: E = X(a) E(b) + X(b) E(a) + E(a) E(b)     (for a square: 2 X(a) E(a) + E(a)^2)
//   trunc to d fewer bits with offset k: E += [k - (2^d - 1), k] ulp(a)   (floor; k ulp if d = 0)
//   sat on an input: exact (in-range samples pass unchanged)
//   approx of f(a): X = f(X(a)) (enclosed), E = +-(the implementation's bound + L max|E(a)|),
//     L = sup |f'|; the lookups and lowbits inside the implementation carry no error of their own
//   sat on an output: E = hull(E(a), 0) + [-(hi - qhi), qlo - lo]   (clamping is monotone
//     and 1-Lipschitz; qlo/qhi are the representable bounds, lo/hi the declared ones),
//     intersected with [qlo - hi, qhi - lo] (both sides lie in their ranges)
// Double operations round outward only when inexact (TwoSum / FMA residuals), so exact
// designs prove exactly 0.
#include "compiler/law/functions.h"
#include "compiler/passes/passes.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::passes {

using namespace ir;

namespace {

double down(double x) {
  return std::nextafter(x, -INFINITY);
}
double up(double x) {
  return std::nextafter(x, INFINITY);
}

// A rounded result and the sign of its rounding error, from error-free transformations
// (TwoSum, and FMA for products): outward rounding steps only where the double operation was
// inexact, so an exact design's bound is exactly 0 (not a denormal) and no bound is looser
// than the arithmetic requires.
struct Rounded {
  double value;
  double error; ///< exact result - value; NaN when unknown (overflow)
};
Rounded sum(double a, double b) {
  double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
Rounded product(double a, double b) {
  double p = a * b;
  return {p, std::fma(a, b, -p)};
}
double lower(Rounded r) {
  return r.error >= 0 ? r.value : down(r.value);
}
double upper(Rounded r) {
  return r.error <= 0 ? r.value : up(r.value);
}

RealInterval add(RealInterval a, RealInterval b) {
  return {lower(sum(a.lo, b.lo)), upper(sum(a.hi, b.hi))};
}
RealInterval neg(RealInterval a) {
  return {-a.hi, -a.lo};
}
RealInterval mul(RealInterval a, RealInterval b) {
  Rounded c[4] = {product(a.lo, b.lo), product(a.lo, b.hi), product(a.hi, b.lo),
                  product(a.hi, b.hi)};
  double lo = INFINITY, hi = -INFINITY;
  for (const Rounded& r : c)
    lo = std::min(lo, lower(r)), hi = std::max(hi, upper(r));
  return {lo, hi};
}
RealInterval square(RealInterval a) {
  Rounded lo2 = product(a.lo, a.lo), hi2 = product(a.hi, a.hi);
  double lo = (a.lo <= 0 && a.hi >= 0) ? 0 : std::min(lower(lo2), lower(hi2));
  return {lo, std::max(upper(lo2), upper(hi2))};
}
RealInterval scale(RealInterval a, double c) {
  return mul(a, {c, c});
}
RealInterval hullZero(RealInterval a) {
  return {std::min(a.lo, 0.0), std::max(a.hi, 0.0)};
}

} // namespace

ErrorInfo errorAnalysis(const Module& m, const std::vector<RealInterval>* box) {
  ErrorInfo info;
  info.exact.assign(m.size(), {0, 0});
  info.error.assign(m.size(), {0, 0});
  info.outputBound.assign(m.outputs.size(), 0);
  std::vector<int> feedsOutput(m.size(), -1);
  for (const auto& op : m.ops)
    if (op.kind == OpKind::Output) feedsOutput[op.a.index] = static_cast<int>(op.imm0);
  auto& X = info.exact;
  auto& E = info.error;
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    double ulpA = op.a.valid() ? std::ldexp(1.0, -m.op(op.a).type.frac) : 0;
    switch (op.kind) {
    case OpKind::Input: {
      const FixFormat& f = m.inputs[static_cast<size_t>(op.imm0)].format;
      double lim = std::ldexp(1.0, f.width - 1 - f.frac);
      X[i] = {-lim, lim - std::ldexp(1.0, -f.frac)};
      break;
    }
    case OpKind::Const: {
      // imm0 * 2^-frac is exact in a double when imm0 fits 53 bits.
      double v = std::ldexp(static_cast<double>(op.imm0), -op.type.frac);
      bool exact = static_cast<int64_t>(static_cast<double>(op.imm0)) == op.imm0;
      X[i] = exact ? RealInterval{v, v} : RealInterval{down(v), up(v)};
      break;
    }
    case OpKind::Add:
      X[i] = add(X[op.a.index], X[op.b.index]);
      E[i] = add(E[op.a.index], E[op.b.index]);
      break;
    case OpKind::Sub:
      X[i] = add(X[op.a.index], neg(X[op.b.index]));
      E[i] = add(E[op.a.index], neg(E[op.b.index]));
      break;
    case OpKind::Neg:
      X[i] = neg(X[op.a.index]);
      E[i] = neg(E[op.a.index]);
      break;
    case OpKind::CSign: {
      // With an exact select both sides negate alike: E(a) or -E(a). An inexact select may pick
      // the other sign, and then fixed - exact = +-(fixed a + exact a).
      RealInterval xa = X[op.a.index], ea = E[op.a.index], es = E[op.b.index];
      X[i] = {std::min(xa.lo, -xa.hi), std::max(xa.hi, -xa.lo)};
      double e = std::max(-ea.lo, ea.hi);
      if (es.lo != 0 || es.hi != 0) e = upper(sum(e, 2 * std::max(-xa.lo, xa.hi))); // *2 is exact
      E[i] = {-e, e};
      break;
    }
    case OpKind::Mul: {
      RealInterval xa = X[op.a.index], ea = E[op.a.index];
      if (op.a == op.b) {
        X[i] = square(xa);
        E[i] = add(scale(mul(xa, ea), 2), square(ea));
      } else {
        RealInterval xb = X[op.b.index], eb = E[op.b.index];
        X[i] = mul(xa, xb);
        E[i] = add(add(mul(xa, eb), mul(xb, ea)), mul(ea, eb));
      }
      break;
    }
    case OpKind::CMul: {
      double c = std::ldexp(static_cast<double>(op.imm0), static_cast<int>(op.imm1));
      X[i] = scale(X[op.a.index], c);
      E[i] = scale(E[op.a.index], c);
      break;
    }
    case OpKind::Shift: {
      double c = std::ldexp(1.0, static_cast<int>(op.imm0));
      X[i] = scale(X[op.a.index], c);
      E[i] = scale(E[op.a.index], c);
      break;
    }
    case OpKind::Trunc: {
      X[i] = X[op.a.index];
      int d = m.op(op.a).type.frac - static_cast<int>(op.imm0);
      // floor((a + k ulp) / 2^d) 2^d - a lies in [k - (2^d - 1), k] ulp; with d = 0 it is k ulp.
      double k = static_cast<double>(op.imm1);
      RealInterval delta{0, 0};
      if (d > 0)
        delta = {lower(product(k - (std::ldexp(1.0, d) - 1), ulpA)), upper(product(k, ulpA))};
      else if (op.imm1 != 0)
        delta = {lower(product(k, ulpA)), upper(product(k, ulpA))};
      E[i] = add(E[op.a.index], delta);
      break;
    }
    case OpKind::Sat: {
      double scaleF = std::ldexp(1.0, -op.type.frac);
      double qlo = static_cast<double>(op.imm0) * scaleF,
             qhi = static_cast<double>(op.imm1) * scaleF;
      RealInterval xa = X[op.a.index];
      X[i] = {std::clamp(xa.lo, qlo, qhi), std::clamp(xa.hi, qlo, qhi)};
      if (box && m.op(op.a).kind == OpKind::Input) {
        // An input's saturation: its value lies in the box (the caller's sub-box).
        const RealInterval& b = (*box)[static_cast<size_t>(m.op(op.a).imm0)];
        X[i] = {std::max(X[i].lo, b.lo), std::min(X[i].hi, b.hi)};
      }
      if (feedsOutput[i] < 0) {
        E[i] = E[op.a.index];
      } else {
        const Port& p = m.outputs[static_cast<size_t>(feedsOutput[i])];
        // The representable bounds sit inside the declared ones by less than one ulp.
        double gapHi = toDoubleUp(p.qhi - mpq_class(qhi));
        double gapLo = toDoubleUp(mpq_class(qlo) - p.qlo);
        E[i] = add(hullZero(E[op.a.index]), {-gapHi, gapLo});
        // And however large the error before the clamp, the output lies in [qlo, qhi] and the
        // reference clip(L_impl) in [lo, hi]: no error exceeds that.
        RealInterval reach{toDoubleDown(mpq_class(qlo) - p.qhi),
                           toDoubleUp(mpq_class(qhi) - p.qlo)};
        E[i] = {std::max(E[i].lo, reach.lo), std::min(E[i].hi, reach.hi)};
        X[i] = {std::max(X[i].lo, toDoubleDown(p.qlo)), std::min(X[i].hi, toDoubleUp(p.qhi))};
      }
      break;
    }
    case OpKind::Reg:
      X[i] = X[op.a.index];
      E[i] = E[op.a.index];
      break;
    case OpKind::Lookup: {
      // Inside a function's implementation: exact integer maps, judged as a whole at its approx.
      const auto& values = m.tables[static_cast<size_t>(op.imm0)].values;
      auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      X[i] = {std::ldexp(static_cast<double>(*lo), -op.type.frac),
              std::ldexp(static_cast<double>(*hi), -op.type.frac)};
      if (static_cast<int64_t>(static_cast<double>(*lo)) != *lo) X[i].lo = down(X[i].lo);
      if (static_cast<int64_t>(static_cast<double>(*hi)) != *hi) X[i].hi = up(X[i].hi);
      break;
    }
    case OpKind::LowBits:
      X[i] = {0, std::ldexp(std::ldexp(1.0, static_cast<int>(op.imm0)) - 1, -op.type.frac)};
      break;
    case OpKind::Approx: {
      // fixed - exact = (F(fixed a) - f(fixed a)) + (f(fixed a) - f(exact a)): the
      // implementation's own bound for the first, |f'| <= L times |E(a)| for the second.
      auto f = static_cast<MathFunction>(op.imm0);
      RealInterval xa = X[op.a.index], ea = E[op.a.index];
      FunctionRange image = functionImage(f, xa.lo, xa.hi);
      X[i] = {image.lo, image.hi};
      double own = std::ldexp(static_cast<double>(op.imm1), -(op.type.frac + kApproxGuardBits));
      double carried = upper(product(maxFirstDerivative(f), std::max(-ea.lo, ea.hi)));
      double total = upper(sum(own, carried));
      E[i] = {-total, total};
      break;
    }
    case OpKind::Output: {
      RealInterval e = E[op.a.index];
      info.outputBound[static_cast<size_t>(op.imm0)] = std::max(std::fabs(e.lo), std::fabs(e.hi));
      break;
    }
    }
  }
  return info;
}

std::vector<double> subdividedBound(const Module& m, int maxBoxes) {
  // The saturated ranges of the inputs, as the analysis sees them.
  size_t n = m.inputs.size();
  std::vector<RealInterval> whole(n);
  std::vector<bool> saturated(n, false);
  for (const Op& op : m.ops)
    if (op.kind == OpKind::Sat && m.op(op.a).kind == OpKind::Input) {
      size_t k = static_cast<size_t>(m.op(op.a).imm0);
      double scale = std::ldexp(1.0, -op.type.frac);
      whole[k] = {static_cast<double>(op.imm0) * scale, static_cast<double>(op.imm1) * scale};
      saturated[k] = true;
    }
  std::vector<double> bound = errorAnalysis(m).outputBound;
  std::vector<size_t> dims; // the inputs the law reads
  for (size_t k = 0; k < n; ++k)
    if (saturated[k]) dims.push_back(k);
  int per = 1;
  while (!dims.empty() && std::pow(per + 1, static_cast<double>(dims.size())) <= maxBoxes)
    ++per;
  if (per < 2) return bound;
  std::fill(bound.begin(), bound.end(), 0.0);
  // Sub-boxes overlap at their edges (outward-rounded cuts), so every value is covered.
  std::vector<int> at(n, 0);
  std::vector<RealInterval> box(n, RealInterval{-INFINITY, INFINITY});
  for (bool more = true; more;) {
    for (size_t k : dims) {
      double w = (whole[k].hi - whole[k].lo) / per;
      box[k] = {at[k] == 0 ? whole[k].lo : down(whole[k].lo + w * at[k]),
                at[k] == per - 1 ? whole[k].hi : up(whole[k].lo + w * (at[k] + 1))};
    }
    std::vector<double> b = errorAnalysis(m, &box).outputBound;
    for (size_t o = 0; o < bound.size(); ++o)
      bound[o] = std::max(bound[o], b[o]);
    more = false;
    for (size_t d = 0; d < dims.size() && !more; ++d) {
      if (++at[dims[d]] < per)
        more = true;
      else
        at[dims[d]] = 0;
    }
  }
  return bound;
}

} // namespace shiftlaw::passes
