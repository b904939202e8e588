// Outward-rounded interval arithmetic on doubles, for the error analyses. A double operation
// rounds outward only when it was inexact (TwoSum and FMA residuals), so exact designs prove
// exactly 0 and no bound is looser than the arithmetic requires.
#pragma once

#include "compiler/passes/passes.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::passes::interval {

inline double down(double x) {
  return std::nextafter(x, -INFINITY);
}
inline double up(double x) {
  return std::nextafter(x, INFINITY);
}

/// A rounded result and the sign of its rounding error.
struct Rounded {
  double value;
  double error; ///< exact result - value; NaN when unknown (overflow)
};
inline Rounded sum(double a, double b) {
  double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
inline Rounded product(double a, double b) {
  double p = a * b;
  return {p, std::fma(a, b, -p)};
}
inline double lower(Rounded r) {
  return r.error >= 0 ? r.value : down(r.value);
}
inline double upper(Rounded r) {
  return r.error <= 0 ? r.value : up(r.value);
}

inline RealInterval add(RealInterval a, RealInterval b) {
  return {lower(sum(a.lo, b.lo)), upper(sum(a.hi, b.hi))};
}
inline RealInterval neg(RealInterval a) {
  return {-a.hi, -a.lo};
}
inline RealInterval mul(RealInterval a, RealInterval b) {
  Rounded c[4] = {product(a.lo, b.lo), product(a.lo, b.hi), product(a.hi, b.lo),
                  product(a.hi, b.hi)};
  double lo = INFINITY, hi = -INFINITY;
  for (const Rounded& r : c)
    lo = std::min(lo, lower(r)), hi = std::max(hi, upper(r));
  return {lo, hi};
}
inline RealInterval square(RealInterval a) {
  Rounded lo2 = product(a.lo, a.lo), hi2 = product(a.hi, a.hi);
  double lo = (a.lo <= 0 && a.hi >= 0) ? 0 : std::min(lower(lo2), lower(hi2));
  return {lo, std::max(upper(lo2), upper(hi2))};
}
inline RealInterval scale(RealInterval a, double c) {
  return mul(a, {c, c});
}
inline RealInterval hullZero(RealInterval a) {
  return {std::min(a.lo, 0.0), std::max(a.hi, 0.0)};
}
/// Both enclose the same quantity, so their intersection does.
inline RealInterval meet(RealInterval a, RealInterval b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

} // namespace shiftlaw::passes::interval
