// The one reader of quantiser spellings (compile --coeffs, distill --quant) and the values a
// Quantizer produces. A spelling is a kind and colon-separated integers:
//   keep | none | sbq[:MIN:MAX] | csd:K[:MIN:MAX] | fixed:F
// Each flag accepts what it always has (coefficients.h lists both); the integers are plain
// decimals (an optional '-' and digits) for both.
#include "compiler/law/coefficients.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <optional>
#include <string_view>

namespace shiftlaw {

namespace {

/// A plain decimal integer within +-999999, or nothing.
std::optional<int> plainInt(std::string_view s) {
  size_t i = !s.empty() && s[0] == '-' ? 1 : 0;
  if (s.size() == i || s.size() - i > 6) return std::nullopt;
  int v = 0;
  for (size_t k = i; k < s.size(); ++k) {
    if (s[k] < '0' || s[k] > '9') return std::nullopt;
    v = v * 10 + (s[k] - '0');
  }
  return i ? -v : v;
}

/// A spelling split at its colons: the kind, then each argument's text.
struct Spelling {
  std::string kind;
  std::vector<std::string> args;
};

Spelling split(const std::string& text) {
  Spelling s;
  size_t at = text.find(':');
  s.kind = text.substr(0, at);
  while (at != std::string::npos) {
    size_t next = text.find(':', at + 1);
    s.args.push_back(text.substr(at + 1, next == std::string::npos ? next : next - at - 1));
    at = next;
  }
  return s;
}

/// The arguments as integers; nothing if one is not a plain decimal (`bad`: which).
std::optional<std::vector<int>> integers(const Spelling& s, std::string* bad) {
  std::vector<int> out;
  for (const auto& a : s.args) {
    std::optional<int> v = plainInt(a);
    if (!v) {
      *bad = a;
      return std::nullopt;
    }
    out.push_back(*v);
  }
  return out;
}

/// distill --quant.
Quantizer parseQuant(const std::string& text) {
  using Kind = Quantizer::Kind;
  Spelling s = split(text);
  std::string bad;
  std::optional<std::vector<int>> parsed = integers(s, &bad);
  if (!parsed)
    userError(nullptr, {}, "E-usage",
              fmt::format("--quant '{}': '{}' is not an integer", text, bad));
  const std::vector<int>& args = *parsed;
  Quantizer q;
  auto range = [&](size_t at) {
    if (args.size() == at) return;
    if (args.size() != at + 2 || args[at] > args[at + 1])
      userError(nullptr, {}, "E-usage",
                fmt::format("--quant '{}': expected MIN:MAX exponents", text));
    q.range = {args[at], args[at + 1]};
  };
  if (s.kind == "none" && args.empty()) return q;
  if (s.kind == "sbq") {
    q.kind = Kind::Sbq;
    range(0);
    return q;
  }
  if (s.kind == "csd" && !args.empty() && args[0] >= 1 && args[0] <= 8) {
    q.kind = Kind::Csd;
    q.digits = args[0];
    range(1);
    return q;
  }
  if (s.kind == "fixed" && args.size() == 1 && args[0] >= 0 && args[0] <= 30) {
    q.kind = Kind::Fixed;
    q.fracBits = args[0];
    return q;
  }
  userError(
      nullptr, {}, "E-usage",
      fmt::format("--quant '{}': expected none, sbq[:MIN:MAX], csd:K[:MIN:MAX] or fixed:F", text));
}

/// compile --coeffs, with --sbq-range's exponents when given.
Quantizer parseCoeffs(const std::string& text, const std::string& rangeText) {
  using Kind = Quantizer::Kind;
  Spelling s = split(text);
  std::string bad;
  std::optional<std::vector<int>> args = integers(s, &bad);
  Quantizer q;
  if (s.kind == "keep" && s.args.empty()) {
  } else if (s.kind == "sbq" && s.args.empty()) {
    q.kind = Kind::Sbq;
  } else if (s.kind == "csd" && args && args->size() == 1 && s.args[0].size() <= 2 &&
             (*args)[0] >= 1) {
    q.kind = Kind::Csd;
    q.digits = (*args)[0];
    q.range = {-24, 15};
  } else {
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown --coeffs '{}' (expected keep, sbq or csd:K with K >= 1)", text));
  }
  if (rangeText.empty()) return q;
  std::optional<std::vector<int>> r = integers(split(":" + rangeText), &bad);
  if (!r || r->size() != 2 || (*r)[0] > (*r)[1] || (*r)[0] < -48 || (*r)[1] > 48)
    userError(nullptr, {}, "E-usage",
              fmt::format("--sbq-range '{}': expected MIN:MAX, e.g. -6:3", rangeText));
  q.range = {(*r)[0], (*r)[1]};
  return q;
}

} // namespace

Quantizer Quantizer::parse(const std::string& text, Flag flag, const std::string& rangeText) {
  return flag == Flag::Coeffs ? parseCoeffs(text, rangeText) : parseQuant(text);
}

std::string Quantizer::describe() const {
  switch (kind) {
  case Kind::Keep:
    return "keep";
  case Kind::Sbq:
    return fmt::format("sbq[2^{}..2^{}]", range.minExp, range.maxExp);
  case Kind::Csd:
    return fmt::format("csd:{}[2^{}..2^{}]", digits, range.minExp, range.maxExp);
  case Kind::Fixed:
    return fmt::format("fixed:{}", fracBits);
  }
  return "?";
}

std::string Quantizer::spelling() const {
  switch (kind) {
  case Kind::Keep:
    return "none";
  case Kind::Sbq:
    return fmt::format("sbq:{}:{}", range.minExp, range.maxExp);
  case Kind::Csd:
    return fmt::format("csd:{}:{}:{}", digits, range.minExp, range.maxExp);
  case Kind::Fixed:
    return fmt::format("fixed:{}", fracBits);
  }
  return "none";
}

mpq_class Quantizer::apply(const mpq_class& c) const {
  switch (kind) {
  case Kind::Keep:
    return c;
  case Kind::Sbq:
    return quantizeSbq(c, range);
  case Kind::Csd:
    return quantizeCsd(c, digits, range);
  case Kind::Fixed:
    return roundToGrid(c, fracBits);
  }
  return c;
}

double Quantizer::operator()(double c) const {
  if (kind == Kind::Keep) return c;
  return apply(mpq_class(c)).get_d(); // mpq_class(c) is exact
}

} // namespace shiftlaw
