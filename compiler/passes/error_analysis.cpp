// error-analysis: a proof, by interval arithmetic, of how far each value is from its exact
// L_impl value. Every double operation is rounded outward, so the bounds are sound.
//
// For each value v: X(v) encloses its exact value (all truncs taken as identity) and E(v)
// encloses fixed(v) - exact(v), over every input vector in the box. Rules:
//   add/sub/neg: X and E combine linearly.        shift/cmul: scale by the constant.
//   mul: E = X(a) E(b) + X(b) E(a) + E(a) E(b)     (for a square: 2 X(a) E(a) + E(a)^2)
//   trunc to d fewer bits with offset k: E += [k - (2^d - 1), k] ulp(a)   (floor)
//   sat on an input: exact (in-range samples pass unchanged)
//   sat on an output: E = hull(E(a), 0) + [-(hi - qhi), qlo - lo]   (clamping is monotone
//     and 1-Lipschitz; qlo/qhi are the representable bounds, lo/hi the declared ones)
#include "compiler/passes/passes.h"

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

RealInterval add(RealInterval a, RealInterval b) {
  return {down(a.lo + b.lo), up(a.hi + b.hi)};
}
RealInterval neg(RealInterval a) {
  return {-a.hi, -a.lo};
}
RealInterval mul(RealInterval a, RealInterval b) {
  double c[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {down(*std::min_element(c, c + 4)), up(*std::max_element(c, c + 4))};
}
RealInterval square(RealInterval a) {
  double lo2 = a.lo * a.lo, hi2 = a.hi * a.hi;
  double lo = (a.lo <= 0 && a.hi >= 0) ? 0 : std::min(lo2, hi2);
  return {lo == 0 ? 0 : down(lo), up(std::max(lo2, hi2))};
}
RealInterval scale(RealInterval a, double c) {
  return mul(a, {c, c});
}
RealInterval hullZero(RealInterval a) {
  return {std::min(a.lo, 0.0), std::max(a.hi, 0.0)};
}

} // namespace

ErrorInfo errorAnalysis(const Module& m) {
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
      double v = std::ldexp(static_cast<double>(op.imm0), -op.type.frac);
      X[i] = {down(v), up(v)};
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
      RealInterval delta{0, 0};
      if (d > 0) {
        double k = static_cast<double>(op.imm1);
        delta = {down((k - (std::ldexp(1.0, d) - 1)) * ulpA), up(k * ulpA)};
      }
      E[i] = add(E[op.a.index], delta);
      break;
    }
    case OpKind::Sat: {
      double scaleF = std::ldexp(1.0, -op.type.frac);
      double qlo = static_cast<double>(op.imm0) * scaleF,
             qhi = static_cast<double>(op.imm1) * scaleF;
      RealInterval xa = X[op.a.index];
      X[i] = {std::clamp(xa.lo, qlo, qhi), std::clamp(xa.hi, qlo, qhi)};
      if (feedsOutput[i] < 0) {
        E[i] = E[op.a.index];
      } else {
        const Port& p = m.outputs[static_cast<size_t>(feedsOutput[i])];
        // The representable bounds sit inside the declared ones by less than one ulp.
        double gapHi = up(toDoubleUp(p.qhi - mpq_class(qhi)));
        double gapLo = up(toDoubleUp(mpq_class(qlo) - p.qlo));
        E[i] = add(hullZero(E[op.a.index]), {-gapHi, gapLo});
        X[i] = {std::max(X[i].lo, toDoubleDown(p.qlo)), std::min(X[i].hi, toDoubleUp(p.qhi))};
      }
      break;
    }
    case OpKind::Reg:
      X[i] = X[op.a.index];
      E[i] = E[op.a.index];
      break;
    case OpKind::Output: {
      RealInterval e = E[op.a.index];
      info.outputBound[static_cast<size_t>(op.imm0)] = std::max(std::fabs(e.lo), std::fabs(e.hi));
      break;
    }
    }
  }
  return info;
}

} // namespace shiftlaw::passes
