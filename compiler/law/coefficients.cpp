#include "compiler/law/coefficients.h"

#include "compiler/law/polynomial.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw {

std::vector<SignedDigit> csdDigits(const mpq_class& dyadic) {
  SHIFTLAW_ASSERT(isDyadic(dyadic), "csdDigits needs a dyadic rational");
  if (dyadic == 0) return {};
  // dyadic = m / 2^k with m odd or k = 0.
  int k = static_cast<int>(mpz_sizeinbase(dyadic.get_den().get_mpz_t(), 2)) - 1;
  mpz_class m = dyadic.get_num();
  std::vector<SignedDigit> lsbFirst;
  int position = -k;
  // Non-adjacent form: take m mod 4 to choose +1 or -1 at each odd step.
  while (m != 0) {
    if (mpz_odd_p(m.get_mpz_t())) {
      mpz_class mod4 = m & 3; // two's-complement semantics give 1 or 3
      int digit = mod4 == 1 ? 1 : -1;
      lsbFirst.push_back({digit, position});
      m -= digit;
    }
    m >>= 1; // exact: m is even here
    ++position;
  }
  std::reverse(lsbFirst.begin(), lsbFirst.end());
  return lsbFirst;
}

std::vector<mpq_class> sbqValues(ExponentRange range) {
  std::vector<mpq_class> values{0};
  for (int a = range.minExp; a <= range.maxExp; ++a) {
    values.push_back(pow2(a));
    for (int b = range.minExp; b < a; ++b) {
      values.push_back(pow2(a) + pow2(b));
      values.push_back(pow2(a) - pow2(b));
    }
  }
  size_t positive = values.size();
  for (size_t i = 1; i < positive; ++i)
    values.push_back(-values[i]);
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

namespace {

size_t digitCount(const mpq_class& v) {
  return csdDigits(v).size();
}

/// The nearest of a sorted candidate set, ties toward fewer digits, then smaller magnitude.
mpq_class nearestOf(const std::vector<mpq_class>& sorted, const mpq_class& c) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), c);
  if (it == sorted.end()) return sorted.back();
  if (it == sorted.begin()) return sorted.front();
  const mpq_class& hi = *it;
  const mpq_class& lo = *(it - 1);
  mpq_class dHi = hi - c, dLo = c - lo;
  if (dHi != dLo) return dHi < dLo ? hi : lo;
  size_t nHi = digitCount(hi), nLo = digitCount(lo);
  if (nHi != nLo) return nHi < nLo ? hi : lo;
  return abs(hi) < abs(lo) ? hi : lo;
}

} // namespace

mpq_class quantizeSbq(const mpq_class& c, ExponentRange range) {
  return nearestOf(sbqValues(range), c);
}

mpq_class quantizeCsd(const mpq_class& c, int digits, ExponentRange range) {
  if (digits <= 2) {
    std::vector<mpq_class> values{0};
    for (int a = range.minExp; a <= range.maxExp; ++a) {
      values.push_back(pow2(a));
      values.push_back(-pow2(a));
      if (digits == 2)
        for (int b = range.minExp; b <= a; ++b)
          for (int sb : {1, -1})
            for (int sa : {1, -1})
              values.push_back(sa * pow2(a) + sb * pow2(b));
    }
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    return nearestOf(values, c);
  }
  mpq_class approx = 0;
  for (int d = 0; d < digits; ++d) {
    mpq_class residual = c - approx;
    if (residual == 0) break;
    mpq_class best = 0;
    mpq_class bestErr = abs(residual);
    for (int e = range.minExp; e <= range.maxExp; ++e) {
      mpq_class step = residual > 0 ? pow2(e) : -pow2(e);
      mpq_class err = abs(residual - step);
      if (err < bestErr) {
        bestErr = err;
        best = step;
      }
    }
    if (best == 0) break;
    approx += best;
  }
  return approx;
}

mpq_class roundToGrid(const mpq_class& c, int fracBits) {
  mpq_class scaled = c * pow2(fracBits);
  mpz_class num = abs(scaled.get_num()), den = scaled.get_den();
  mpz_class q = (2 * num + den) / (2 * den); // round half away from zero
  mpq_class r(c < 0 ? mpz_class(-q) : q);
  return r * pow2(-fracBits);
}

mpq_class snapPrintedSbq(const mpq_class& printed, const std::string& text) {
  size_t point = text.find('.');
  if (point == std::string::npos || text.find_first_of("eE") != std::string::npos) return printed;
  int decimals = static_cast<int>(text.size() - point - 1);
  static const std::vector<mpq_class> grid = sbqValues({-6, 3});
  mpq_class halfDigit(1, 2);
  for (int i = 0; i < decimals; ++i)
    halfDigit /= 10;
  mpq_class nearest = nearestOf(grid, printed);
  return abs(nearest - printed) <= halfDigit ? nearest : printed;
}

} // namespace shiftlaw
