// The documented limits are the real ones: every row of docs/law-format.md's limits table is
// checked at its value (accepted) and one past it (rejected with the documented code), so the
// docs and the code cannot drift apart again.
#include "compiler/frontend/dialects.h"
#include "compiler/law/law.h"
#include "support/diagnostics.h"
#include "support/run.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <map>
#include <regex>
#include <sstream>

using namespace shiftlaw;

namespace {

struct Limit {
  std::string what, code;
  long value;
};

std::vector<Limit> documentedLimits() {
  std::string doc =
      shiftlaw::testing::readFile(std::string(SHIFTLAW_SOURCE_DIR) + "/docs/law-format.md");
  size_t at = doc.find("### Limits");
  EXPECT_NE(at, std::string::npos);
  std::istringstream in(doc.substr(at));
  std::vector<Limit> limits;
  std::regex row(R"(^\| ([^|]+) \| ([0-9]+) \| (E-[a-z-]+) \|$)");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line) && line.rfind("###", 0) != 0) {
    std::smatch m;
    if (std::regex_match(line, m, row)) limits.push_back({m[1], m[3], std::stol(m[2])});
  }
  return limits;
}

std::string inputs(int n) {
  std::string s;
  for (int i = 0; i < n; ++i)
    s += fmt::format("input x{} in [-1, 1]\n", i);
  return s;
}

/// A law that reaches `n` of the quantity the row describes.
std::string lawAt(const std::string& what, long n) {
  const std::string out = "output u in [-2, 2]\n";
  if (what.rfind("degree", 0) == 0) return inputs(1) + out + fmt::format("u = 2^-20 * x0^{}\n", n);
  if (what.rfind("terms", 0) == 0) {
    // n distinct monomials over 64 inputs: 1, the x_i, then products of 2, 3, 4 inputs.
    std::string sum = "u = 2^-30 * (1";
    long count = 1;
    for (int i = 0; i < 64 && count < n; ++i, ++count)
      sum += fmt::format(" + x{}", i);
    for (int i = 0; i < 64 && count < n; ++i)
      for (int j = i; j < 64 && count < n; ++j, ++count)
        sum += fmt::format(" + x{}*x{}", i, j);
    for (int i = 0; i < 64 && count < n; ++i)
      for (int j = i; j < 64 && count < n; ++j)
        for (int k = j; k < 64 && count < n; ++k, ++count)
          sum += fmt::format(" + x{}*x{}*x{}", i, j, k);
    for (int i = 0; i < 64 && count < n; ++i)
      for (int j = i; j < 64 && count < n; ++j)
        for (int k = j; k < 64 && count < n; ++k)
          for (int l = k; l < 64 && count < n; ++l, ++count)
            sum += fmt::format(" + x{}*x{}*x{}*x{}", i, j, k, l);
    EXPECT_EQ(count, n);
    return inputs(64) + out + sum + ")\n";
  }
  if (what.rfind("inputs", 0) == 0) return inputs(static_cast<int>(n)) + out + "u = x0\n";
  if (what.rfind("nesting", 0) == 0)
    return inputs(1) + out + "u = " + std::string(static_cast<size_t>(n), '(') + "x0" +
           std::string(static_cast<size_t>(n), ')') + "\n";
  if (what.rfind("let depth", 0) == 0) {
    std::string s = inputs(1) + out + "let l1 = x0 / 2\n";
    for (long k = 2; k <= n; ++k)
      s += fmt::format("let l{} = l{} / 2\n", k, k - 1);
    return s + fmt::format("u = l{}\n", n);
  }
  if (what.rfind("exponent of a constant", 0) == 0)
    return inputs(1) + out + fmt::format("u = 2^-{} * x0\n", n);
  ADD_FAILURE() << "no generator for the documented limit '" << what << "'";
  return "";
}

/// "" when the law is accepted, else the error's code.
std::string analyze(const std::string& text) {
  try {
    analyzeLaw(parseLawText("limit.law", text, {}));
  } catch (const UserError& e) {
    return e.code();
  }
  return "";
}

TEST(Limits, EveryDocumentedLimitHoldsExactly) {
  std::vector<Limit> limits = documentedLimits();
  ASSERT_GE(limits.size(), 6u) << "the limits table of docs/law-format.md was not found";
  for (const Limit& l : limits) {
    EXPECT_EQ(analyze(lawAt(l.what, l.value)), "") << l.what << " = " << l.value << " rejected";
    EXPECT_EQ(analyze(lawAt(l.what, l.value + 1)), l.code)
        << l.what << " = " << l.value + 1 << " accepted or another code";
  }
}

TEST(Limits, ProductsAreRefusedBeforeTheyExpand) {
  // (a + ... ) * (b + ...) with 500 x 500 terms: 250,000 pairs, over the documented 200,000.
  std::string a = "(1", b = "(1";
  for (int i = 0; i < 64; ++i)
    for (int j = i; j < 64 && a.size() < 500 * 10; ++j)
      a += fmt::format(" + x{}*x{}", i, j), b += fmt::format(" + x{}*x{}*x0", i, j);
  EXPECT_EQ(analyze(inputs(64) + "output u in [-2, 2]\nu = 2^-40 * " + a + ") * " + b + ")\n"),
            "E-limit");
}

} // namespace
