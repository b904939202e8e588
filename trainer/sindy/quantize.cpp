#include "trainer/sindy/quantize.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace shiftlaw::sindy {

namespace {

std::vector<int> ints(const std::string& text, const std::string& whole) {
  std::vector<int> out;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, ':')) {
    try {
      size_t used = 0;
      out.push_back(std::stoi(part, &used));
      if (used != part.size()) throw 0;
    } catch (...) {
      userError(nullptr, {}, "E-usage",
                fmt::format("--quant '{}': '{}' is not an integer", whole, part));
    }
  }
  return out;
}

} // namespace

Quantizer Quantizer::parse(const std::string& text) {
  Quantizer q;
  auto colon = text.find(':');
  std::string kind = text.substr(0, colon);
  std::vector<int> args =
      colon == std::string::npos ? std::vector<int>{} : ints(text.substr(colon + 1), text);
  auto range = [&](size_t at) {
    if (args.size() == at) return;
    if (args.size() != at + 2 || args[at] > args[at + 1])
      userError(nullptr, {}, "E-usage",
                fmt::format("--quant '{}': expected MIN:MAX exponents", text));
    q.range = {args[at], args[at + 1]};
  };
  if (kind == "none" && args.empty()) return q;
  if (kind == "sbq") {
    q.kind = Kind::Sbq;
    range(0);
    return q;
  }
  if (kind == "csd" && !args.empty() && args[0] >= 1 && args[0] <= 8) {
    q.kind = Kind::Csd;
    q.digits = args[0];
    range(1);
    return q;
  }
  if (kind == "fixed" && args.size() == 1 && args[0] >= 0 && args[0] <= 30) {
    q.kind = Kind::Fixed;
    q.fracBits = args[0];
    return q;
  }
  userError(
      nullptr, {}, "E-usage",
      fmt::format("--quant '{}': expected none, sbq[:MIN:MAX], csd:K[:MIN:MAX] or fixed:F", text));
}

std::string Quantizer::describe() const {
  switch (kind) {
  case Kind::None:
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

double Quantizer::operator()(double c) const {
  mpq_class v(c); // exact
  switch (kind) {
  case Kind::None:
    return c;
  case Kind::Sbq:
    return quantizeSbq(v, range).get_d();
  case Kind::Csd:
    return quantizeCsd(v, digits, range).get_d();
  case Kind::Fixed:
    return roundToGrid(v, fracBits).get_d();
  }
  return c;
}

MatrixXd quantizeAll(const MatrixXd& coef, const Quantizer& q) {
  MatrixXd out = coef;
  for (long t = 0; t < out.rows(); ++t)
    for (long f = 0; f < out.cols(); ++f)
      out(t, f) = out(t, f) == 0 ? 0 : q(out(t, f));
  return out;
}

MatrixXd qatRefit(const MatrixXd& theta, const MatrixXd& y, const MatrixXd& coef,
                  const Quantizer& q) {
  MatrixXd out = MatrixXd::Zero(coef.rows(), coef.cols());
  for (long t = 0; t < coef.rows(); ++t) {
    std::vector<long> free;
    for (long f = 0; f < coef.cols(); ++f)
      if (coef(t, f) != 0) free.push_back(f);
    VectorXd residual = y.col(t);
    while (!free.empty()) {
      MatrixXd a(theta.rows(), static_cast<long>(free.size()));
      for (size_t k = 0; k < free.size(); ++k)
        a.col(static_cast<long>(k)) = theta.col(free[k]);
      VectorXd c = lstsq(a, residual);
      Eigen::Index pick = 0;
      c.cwiseAbs().maxCoeff(&pick);
      long f = free[static_cast<size_t>(pick)];
      double v = q(c(pick));
      out(t, f) = v;
      residual -= v * theta.col(f);
      free.erase(free.begin() + pick);
    }
  }
  return out;
}

} // namespace shiftlaw::sindy
