// Fixed-point format choice for ports.
#pragma once

#include "compiler/law/law.h"

namespace shiftlaw {

/// The largest frac F such that fix(width, F) holds [lo, hi].
int fracForWidth(const mpq_class& lo, const mpq_class& hi, int width);
/// The smallest width such that fix(width, frac) holds [lo, hi].
int widthForFrac(const mpq_class& lo, const mpq_class& hi, int frac);
/// True if fix(width, frac) holds [lo, hi].
bool formatHolds(FixFormat f, const mpq_class& lo, const mpq_class& hi);

} // namespace shiftlaw
