#include "compiler/passes/function_table.h"

#include "support/diagnostics.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::passes {

namespace {

int64_t floorShift(int64_t x, int s) {
  return x >= 0 ? x >> s : -((-(x + 1)) >> s) - 1;
}

double sumUp(double a, double b) {
  double s = a + b;
  return std::nextafter(s, INFINITY); // one step up covers the addition's rounding
}

} // namespace

int romBlocks4K(size_t depth, int width) {
  int perBlock = depth <= 256 ? 16 : depth <= 512 ? 8 : depth <= 1024 ? 4 : 2;
  int deep = depth <= 2048 ? 1 : static_cast<int>((depth + 2047) / 2048);
  int blocks = deep * ((width + perBlock - 1) / perBlock);
  return depth * static_cast<size_t>(width) > 1024 * static_cast<size_t>(blocks) ? blocks : 0;
}

FunctionTablePlan planFunctionTable(MathFunction f, int64_t lo, int64_t hi, int argFrac,
                                    int outFrac, int maxAddrBits, TableArgument unit) {
  SHIFTLAW_ASSERT(lo <= hi, "empty function argument range");
  bool turns = unit == TableArgument::Turns;
  SHIFTLAW_ASSERT(!turns || f != MathFunction::Tanh, "tanh has no period to count in turns");
  // (2 pi)^2 = 39.47841760435743..., rounded up in the last printed digit.
  double curvature = maxSecondDerivative(f) * (turns ? 39.47841760435744 : 1.0);
  auto entry = [&](int64_t code) {
    return turns ? roundedTurnFunctionValue(f, code, argFrac, outFrac)
                 : roundedFunctionValue(f, code, argFrac, outFrac);
  };
  // Widest s with curvature 2^(2(s - argFrac) - 3) <= 2^-(outFrac + 1).
  int s = static_cast<int>(std::floor(argFrac + (2.0 - outFrac - std::log2(curvature)) / 2.0));
  s = std::clamp(s, 0, 62);
  auto segments = [&](int bits) { return floorShift(hi, bits) - floorShift(lo, bits) + 1; };
  while (s < 62 && segments(s) > (int64_t(1) << maxAddrBits))
    ++s;
  FunctionTablePlan p;
  p.segmentBits = s;
  p.segments = segments(s);
  p.addrBits = 1;
  while ((int64_t(1) << p.addrBits) < p.segments)
    ++p.addrBits;
  size_t entries = size_t(1) << p.addrBits;
  p.value.assign(entries, 0);
  if (s > 0) p.slope.assign(entries, 0);
  int64_t first = floorShift(lo, s);
  int64_t mask = static_cast<int64_t>(entries) - 1;
  int64_t next = entry(first * (int64_t(1) << s));
  for (int64_t i = first; i < first + p.segments; ++i) {
    int64_t v = next;
    size_t at = static_cast<size_t>(i & mask);
    p.value[at] = v;
    if (s > 0) {
      next = entry((i + 1) * (int64_t(1) << s));
      p.slope[at] = next - v;
    } else if (i + 1 < first + p.segments) {
      next = entry(i + 1);
    }
  }
  double ulp = std::ldexp(1.0, -outFrac);
  // Table entries are the nearest integers to a 256-bit value of f: a margin of 2^-30 ulp covers
  // that value's own error many times over.
  double slack = std::ldexp(ulp, -30);
  if (s == 0) {
    p.bound = sumUp(ulp / 2, slack);
  } else {
    p.interpolationBound = std::ldexp(curvature, 2 * (s - argFrac) - 3); // exact: times 2^k
    p.bound = sumUp(sumUp(p.interpolationBound, ulp), slack);
  }
  return p;
}

} // namespace shiftlaw::passes
