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
//     intersected with [qlo - hi, qhi - lo] (both sides lie in their ranges); and where
//     X(a) and X(a) + E(a) lie wholly beyond one bound, both clamp: E = that bound's gap
// Double operations round outward only when inexact (TwoSum / FMA residuals), so exact
// designs prove exactly 0.
//
// Alongside E, an affine form A(v) (affine_error.h) tracks which floors an error came from: a
// floor without offset of d <= 16 bits is minus the low d bits of its source's integer, one
// 0/1 symbol per bit shared by every floor of that source (and its shifts); any other floor
// gets a symbol of its own. Products multiply the forms by the other operand's X, and E(a)E(b)
// joins the remainder. E(v) is the intersection of the interval rule and A(v)'s range: both
// enclose fixed(v) - exact(v), and A sees errors cancel that intervals can only add.
#include "compiler/law/functions.h"
#include "compiler/passes/affine_error.h"
#include "compiler/passes/interval.h"
#include "compiler/passes/passes.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace shiftlaw::passes {

using namespace ir;
using namespace interval;

namespace {

constexpr int kMaxBitSymbols = 16;     // a floor of more bits is one symbol
constexpr size_t kMaxAffineTerms = 16; // the smaller join the remainder (more bought nothing)

/// The patterns of v^2 mod 2^kPatternBits over every integer v.
const std::vector<uint32_t>& squarePatterns() {
  static const std::vector<uint32_t> patterns = [] {
    constexpr uint32_t kModulus = 1u << SymbolBits::kPatternBits;
    std::vector<char> seen(kModulus, 0);
    for (uint32_t v = 0; v < kModulus; ++v)
      seen[v * v % kModulus] = 1;
    std::vector<uint32_t> p;
    for (uint32_t r = 0; r < kModulus; ++r)
      if (seen[r]) p.push_back(r);
    return p;
  }();
  return patterns;
}

/// The value whose integer a trunc of `v` floors: shifts only move the binary point and
/// registers only delay, so x2 >> 5 and x2 >> 2 both floor bits of x2.
ValueId bitSource(const Module& m, ValueId v) {
  while (m.op(v).kind == OpKind::Shift || m.op(v).kind == OpKind::Reg)
    v = m.op(v).a;
  return v;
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
  std::vector<char> roundsOutput(m.size(), 0); // what an output's saturation reads
  for (uint32_t i = 0; i < m.size(); ++i)
    if (m.ops[i].kind == OpKind::Sat && feedsOutput[i] >= 0) roundsOutput[m.ops[i].a.index] = 1;
  auto& X = info.exact;
  auto& E = info.error;
  std::vector<AffineError> A(m.size());
  std::map<std::pair<uint32_t, int>, uint32_t> symbols; // (value, bit or -1: a floor's own)
  SymbolBits bits;
  auto symbol = [&](uint32_t value, int bit) {
    auto [at, fresh] = symbols.try_emplace({value, bit}, static_cast<uint32_t>(symbols.size()));
    if (fresh)
      bits.of.push_back(
          {value, bit, bit >= 0 && bit < SymbolBits::kPatternBits && bits.patterns.count(value)});
    return at->second;
  };
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    double ulpA = op.a.valid() ? std::ldexp(1.0, -m.op(op.a).type.frac) : 0;
    bool affine = true; // A[i] is a form of its own, to meet E[i] with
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
      A[i] = A[op.a.index] + A[op.b.index];
      break;
    case OpKind::Sub:
      X[i] = add(X[op.a.index], neg(X[op.b.index]));
      E[i] = add(E[op.a.index], neg(E[op.b.index]));
      A[i] = A[op.a.index] + -A[op.b.index];
      break;
    case OpKind::Neg:
      X[i] = neg(X[op.a.index]);
      E[i] = neg(E[op.a.index]);
      A[i] = -A[op.a.index];
      break;
    case OpKind::CSign: {
      // With an exact select both sides negate alike: E(a) or -E(a). An inexact select may pick
      // the other sign, and then fixed - exact = +-(fixed a + exact a).
      RealInterval xa = X[op.a.index], ea = E[op.a.index], es = E[op.b.index];
      X[i] = {std::min(xa.lo, -xa.hi), std::max(xa.hi, -xa.lo)};
      double e = std::max(-ea.lo, ea.hi);
      if (es.lo != 0 || es.hi != 0) e = upper(sum(e, 2 * std::max(-xa.lo, xa.hi))); // *2 is exact
      E[i] = {-e, e};
      affine = false;
      break;
    }
    case OpKind::Mul: {
      RealInterval xa = X[op.a.index], ea = E[op.a.index];
      if (op.a == op.b) {
        X[i] = square(xa);
        E[i] = add(scale(mul(xa, ea), 2), square(ea));
        A[i] = A[op.a.index] * scale(xa, 2) + AffineError::constant(square(ea));
        // The square's integer is v^2 (a product keeps every fraction bit), whose low bits
        // take few patterns.
        bits.patterns[i] = &squarePatterns();
      } else {
        RealInterval xb = X[op.b.index], eb = E[op.b.index];
        X[i] = mul(xa, xb);
        E[i] = add(add(mul(xa, eb), mul(xb, ea)), mul(ea, eb));
        A[i] = A[op.b.index] * xa + A[op.a.index] * xb + AffineError::constant(mul(ea, eb));
      }
      break;
    }
    case OpKind::CMul: {
      double c = std::ldexp(static_cast<double>(op.imm0), static_cast<int>(op.imm1));
      X[i] = scale(X[op.a.index], c);
      E[i] = scale(E[op.a.index], c);
      A[i] = A[op.a.index] * RealInterval{c, c};
      break;
    }
    case OpKind::Shift: {
      double c = std::ldexp(1.0, static_cast<int>(op.imm0));
      X[i] = scale(X[op.a.index], c);
      E[i] = scale(E[op.a.index], c);
      A[i] = A[op.a.index] * RealInterval{c, c};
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
      // Without an offset the floor drops the low d bits of its source's integer (in two's
      // complement, past the sign bit too): a symbol for each, shared with every other floor
      // of that source. An offset floors a + k instead, whose bits are not the source's: that
      // floor (and one of more than kMaxBitSymbols bits) gets a symbol of its own.
      AffineError drop;
      ValueId source = bitSource(m, op.a);
      if (d > 0 && op.imm1 == 0 && d <= kMaxBitSymbols) {
        for (int bit = 0; bit < d; ++bit)
          drop.terms.push_back(
              {symbol(source.index, bit), {-std::ldexp(ulpA, bit), -std::ldexp(ulpA, bit)}});
        std::sort(drop.terms.begin(), drop.terms.end(),
                  [](const auto& x, const auto& y) { return x.symbol < y.symbol; });
      } else if (d > 0) {
        double width = lower(sum(delta.lo, -delta.hi));
        drop.terms.push_back({symbol(i, -1), {width, width}});
        drop.rest = {delta.hi, delta.hi};
      } else {
        drop.rest = delta;
      }
      A[i] = A[op.a.index] + drop;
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
        A[i] = A[op.a.index];
      } else {
        affine = false;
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
        // Where the exact value and the fixed one both lie beyond a bound, both clamp to it:
        // the error is the gap between the representable bound and the declared one.
        RealInterval ea = E[op.a.index];
        if (mpq_class(xa.lo) >= p.qhi && lower(sum(xa.lo, ea.lo)) >= qhi)
          E[i] = {-gapHi, 0};
        else if (mpq_class(xa.hi) <= p.qlo && upper(sum(xa.hi, ea.hi)) <= qlo)
          E[i] = {0, gapLo};
        X[i] = {std::max(X[i].lo, toDoubleDown(p.qlo)), std::min(X[i].hi, toDoubleUp(p.qhi))};
      }
      break;
    }
    case OpKind::Reg:
      X[i] = X[op.a.index];
      E[i] = E[op.a.index];
      A[i] = A[op.a.index];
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
      affine = false;
      break;
    }
    case OpKind::Output: {
      RealInterval e = E[op.a.index];
      // A NaN (an overflowed double) proves nothing: the bound is then infinite, never lost.
      bool unknown = std::isnan(e.lo) || std::isnan(e.hi);
      info.outputBound[static_cast<size_t>(op.imm0)] =
          unknown ? INFINITY : std::max(std::fabs(e.lo), std::fabs(e.hi));
      affine = false;
      break;
    }
    }
    if (affine) {
      A[i].truncateTo(kMaxAffineTerms);
      // The bit patterns are worth their cost where the errors have all met: at the output.
      E[i] = meet(E[i], A[i].range(roundsOutput[i] ? &bits : nullptr));
    } else
      A[i] = AffineError::constant(E[i]);
  }
  return info;
}

int subdivisionAnalyses(const Module& m, int maxBoxes) {
  // An analysis costs its ops times their forms' terms, and both grow with the module: past
  // 128 ops, fewer analyses by the square of the size.
  double share =
      std::max(maxBoxes, 0) * std::min(1.0, std::pow(128.0 / std::max<size_t>(m.size(), 1), 2));
  return std::min(std::max(maxBoxes, 0), std::max(static_cast<int>(share), 32));
}

std::vector<double> subdividedBound(const Module& m, int maxBoxes, std::vector<BoundBox>* worst,
                                    size_t keep) {
  // The saturated ranges of the inputs, as the analysis sees them.
  size_t n = m.inputs.size();
  std::vector<RealInterval> whole(n, RealInterval{-INFINITY, INFINITY});
  std::vector<size_t> dims; // the inputs the law reads
  for (const Op& op : m.ops)
    if (op.kind == OpKind::Sat && m.op(op.a).kind == OpKind::Input) {
      size_t k = static_cast<size_t>(m.op(op.a).imm0);
      double scale = std::ldexp(1.0, -op.type.frac);
      whole[k] = {static_cast<double>(op.imm0) * scale, static_cast<double>(op.imm1) * scale};
      dims.push_back(k);
    }
  std::vector<double> root = errorAnalysis(m).outputBound;
  if (worst) *worst = {{whole, root}};
  maxBoxes = subdivisionAnalyses(m, maxBoxes);
  if (dims.empty() || maxBoxes < 2) return root;
  // Branch and bound: the box whose bound is largest (relative to the whole box's, over the
  // outputs) is halved across its widest input, until maxBoxes analyses are spent. Boxes
  // where the bound is small are left whole; boxes around the worst inputs get fine.
  struct Box {
    std::vector<RealInterval> ranges;
    std::vector<double> bound;
    double score = 0;
  };
  auto scoreOf = [&](const std::vector<double>& bound) {
    double s = 0;
    for (size_t o = 0; o < bound.size(); ++o)
      if (root[o] > 0) s = std::max(s, bound[o] / root[o]);
    return s;
  };
  std::vector<Box> boxes{{whole, root, scoreOf(root)}};
  auto byScore = [&](size_t a, size_t b) {
    return boxes[a].score != boxes[b].score ? boxes[a].score < boxes[b].score : a > b;
  };
  std::vector<size_t> heap{0}, leaves;
  for (int analyses = 1; analyses + 2 <= maxBoxes && !heap.empty();) {
    std::pop_heap(heap.begin(), heap.end(), byScore);
    size_t top = heap.back();
    heap.pop_back();
    if (boxes[top].score <= 0) {
      heap.push_back(top); // nothing left to tighten
      break;
    }
    size_t widest = dims[0];
    double widestShare = -1;
    for (size_t k : dims) {
      const RealInterval& r = boxes[top].ranges[k];
      double share = (r.hi - r.lo) / (whole[k].hi - whole[k].lo);
      if (share > widestShare) widest = k, widestShare = share;
    }
    const RealInterval cut = boxes[top].ranges[widest];
    double mid = cut.lo + (cut.hi - cut.lo) / 2;
    if (!(mid > cut.lo && mid < cut.hi)) {
      leaves.push_back(top); // a single point: nothing to halve, a leaf for good
      continue;
    }
    // The halves overlap at the cut (outward-rounded), so every value is covered.
    for (RealInterval half : {RealInterval{cut.lo, up(mid)}, RealInterval{down(mid), cut.hi}}) {
      Box child{boxes[top].ranges, {}, 0};
      child.ranges[widest] = half;
      child.bound = errorAnalysis(m, &child.ranges).outputBound;
      // A half is a subset: its bound may be taken no looser than its parent's.
      for (size_t o = 0; o < child.bound.size(); ++o)
        child.bound[o] = std::min(child.bound[o], boxes[top].bound[o]);
      child.score = scoreOf(child.bound);
      boxes.push_back(std::move(child));
      heap.push_back(boxes.size() - 1);
      std::push_heap(heap.begin(), heap.end(), byScore);
      ++analyses;
    }
  }
  heap.insert(heap.end(), leaves.begin(), leaves.end()); // together they cover the box
  std::vector<double> bound(root.size(), 0.0);
  for (size_t b : heap)
    for (size_t o = 0; o < bound.size(); ++o)
      bound[o] = std::max(bound[o], boxes[b].bound[o]);
  if (worst) {
    std::sort(heap.begin(), heap.end(), [&](size_t a, size_t b) { return byScore(b, a); });
    worst->clear();
    for (size_t k = 0; k < std::min(keep, heap.size()); ++k)
      worst->push_back({boxes[heap[k]].ranges, boxes[heap[k]].bound});
  }
  return bound;
}

} // namespace shiftlaw::passes
