#include "compiler/driver/formats.h"

namespace shiftlaw {

bool formatHolds(FixFormat f, const mpq_class& lo, const mpq_class& hi) {
  mpq_class maxValue = (pow2(f.width - 1) - 1) * pow2(-f.frac);
  mpq_class minValue = -pow2(f.width - 1) * pow2(-f.frac);
  return lo >= minValue && hi <= maxValue;
}

int fracForWidth(const mpq_class& lo, const mpq_class& hi, int width) {
  for (int f = 60; f > -60; --f)
    if (formatHolds({width, f}, lo, hi)) return f;
  return -60;
}

int widthForFrac(const mpq_class& lo, const mpq_class& hi, int frac) {
  for (int w = 2; w < 200; ++w)
    if (formatHolds({w, frac}, lo, hi)) return w;
  return 200;
}

} // namespace shiftlaw
