#include "compiler/law/polynomial.h"

#include <cfloat>
#include <cmath>
#include <numeric>

namespace shiftlaw {

Monomial quotient(const Monomial& m, const Monomial& d) {
  Monomial q(m.size());
  for (size_t i = 0; i < m.size(); ++i)
    q[i] = static_cast<uint16_t>(m[i] - d[i]);
  return q;
}

int degree(const Monomial& m) {
  return std::accumulate(m.begin(), m.end(), 0);
}

bool MonomialOrder::operator()(const Monomial& a, const Monomial& b) const {
  int da = degree(a), db = degree(b);
  if (da != db) return da < db;
  // Within a degree: x0^2 before x0 x1 before x1^2, i.e. lexicographically descending.
  return b < a;
}

std::string monomialName(const Monomial& m, const std::vector<std::string>& varNames) {
  std::string out;
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i] == 0) continue;
    if (!out.empty()) out += ' ';
    out += varNames[i];
    if (m[i] > 1) out += "^" + std::to_string(m[i]);
  }
  return out.empty() ? "1" : out;
}

Polynomial Polynomial::constant(size_t numVars, const mpq_class& value) {
  Polynomial p(numVars);
  p.addTerm(Monomial(numVars, 0), value);
  return p;
}

Polynomial Polynomial::variable(size_t numVars, size_t index) {
  Polynomial p(numVars);
  Monomial m(numVars, 0);
  m[index] = 1;
  p.addTerm(m, 1);
  return p;
}

int Polynomial::degree() const {
  int d = 0;
  for (const auto& [m, c] : terms_)
    d = std::max(d, shiftlaw::degree(m));
  return d;
}

bool Polynomial::isConstant() const {
  return terms_.empty() || (terms_.size() == 1 && shiftlaw::degree(terms_.begin()->first) == 0);
}

mpq_class Polynomial::constantTerm() const {
  return coefficient(Monomial(numVars_, 0));
}

mpq_class Polynomial::coefficient(const Monomial& m) const {
  auto it = terms_.find(m);
  return it == terms_.end() ? mpq_class(0) : it->second;
}

void Polynomial::addTerm(const Monomial& m, const mpq_class& c) {
  if (c == 0) return;
  auto [it, inserted] = terms_.try_emplace(m, c);
  if (!inserted) {
    it->second += c;
    if (it->second == 0) terms_.erase(it);
  }
}

Polynomial& Polynomial::operator+=(const Polynomial& o) {
  for (const auto& [m, c] : o.terms_)
    addTerm(m, c);
  return *this;
}

Polynomial& Polynomial::operator-=(const Polynomial& o) {
  for (const auto& [m, c] : o.terms_)
    addTerm(m, -c);
  return *this;
}

Polynomial Polynomial::operator+(const Polynomial& o) const {
  Polynomial r = *this;
  return r += o;
}

Polynomial Polynomial::operator-(const Polynomial& o) const {
  Polynomial r = *this;
  return r -= o;
}

Polynomial Polynomial::operator-() const {
  return scaled(-1);
}

Polynomial Polynomial::operator*(const Polynomial& o) const {
  Polynomial r(numVars_);
  Monomial m(numVars_);
  for (const auto& [ma, ca] : terms_)
    for (const auto& [mb, cb] : o.terms_) {
      for (size_t i = 0; i < numVars_; ++i)
        m[i] = static_cast<uint16_t>(ma[i] + mb[i]);
      r.addTerm(m, ca * cb);
    }
  return r;
}

Polynomial Polynomial::scaled(const mpq_class& c) const {
  Polynomial r(numVars_);
  if (c == 0) return r;
  for (const auto& [m, v] : terms_)
    r.terms_.emplace(m, v * c);
  return r;
}

Polynomial Polynomial::substitute(const std::vector<Polynomial>& values) const {
  size_t outVars = values.empty() ? 0 : values.front().numVars();
  // Substituting each variable for itself is the identity: no work (a law without stages).
  bool identity = outVars == numVars_ && values.size() == numVars_;
  for (size_t i = 0; identity && i < values.size(); ++i)
    identity =
        values[i].terms_.size() == 1 && values[i].terms_.begin()->second == 1 &&
        values[i].terms_.begin()->first == Polynomial::variable(outVars, i).terms_.begin()->first;
  if (identity) return *this;
  // In place (+=): a sum of n terms costs n insertions, not n copies of the partial sum.
  Polynomial result(outVars);
  for (const auto& [m, c] : terms_) {
    Polynomial term = Polynomial::constant(outVars, c);
    for (size_t i = 0; i < m.size(); ++i)
      for (int k = 0; k < m[i]; ++k)
        term = term * values[i];
    result += term;
  }
  return result;
}

mpq_class Polynomial::evaluate(const std::vector<mpq_class>& point) const {
  mpq_class sum = 0;
  for (const auto& [m, c] : terms_) {
    mpq_class term = c;
    for (size_t i = 0; i < m.size(); ++i)
      for (int k = 0; k < m[i]; ++k)
        term *= point[i];
    sum += term;
  }
  return sum;
}

bool parseExactDecimal(const std::string& text, mpq_class& out) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  std::string digits;
  int fractionDigits = 0;
  bool seenDigit = false, seenPoint = false;
  for (; i < text.size(); ++i) {
    char ch = text[i];
    if (ch >= '0' && ch <= '9') {
      digits += ch;
      seenDigit = true;
      if (seenPoint) ++fractionDigits;
    } else if (ch == '.' && !seenPoint) {
      seenPoint = true;
    } else {
      break;
    }
  }
  if (!seenDigit) return false;
  long exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool expNegative = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) expNegative = text[i++] == '-';
    if (i >= text.size()) return false;
    for (; i < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9') return false;
      exponent = exponent * 10 + (text[i] - '0');
      if (exponent > 100000) return false;
    }
    if (expNegative) exponent = -exponent;
  }
  if (i != text.size()) return false;
  long scale = exponent - fractionDigits;
  if (scale > 400 || scale < -400 - static_cast<long>(digits.size())) return false;
  mpz_class mantissa(digits, 10);
  mpz_class power;
  mpz_ui_pow_ui(power.get_mpz_t(), 10, static_cast<unsigned long>(std::labs(scale)));
  out = scale >= 0 ? mpq_class(mantissa * power) : mpq_class(mantissa, power);
  out.canonicalize();
  if (negative) out = -out;
  return true;
}

bool isDyadic(const mpq_class& q) {
  const mpz_class& den = q.get_den();
  return mpz_popcount(den.get_mpz_t()) == 1;
}

mpq_class exactFromDouble(double v) {
  mpq_class q(v); // GMP converts doubles exactly
  return q;
}

double toDouble(const mpq_class& q) {
  // mpq_get_d truncates; pick the nearer of the two neighbours.
  double down = toDoubleDown(q), up = toDoubleUp(q);
  if (down == up) return down;
  if (!std::isfinite(down) || !std::isfinite(up)) return sgn(q) > 0 ? up : down; // overflows

  mpq_class dd = q - mpq_class(down), du = mpq_class(up) - q;
  return du < dd ? up : down;
}

double toDoubleDown(const mpq_class& q) {
  double d = mpq_get_d(q.get_mpq_t()); // rounds toward zero
  // Beyond the double range mpq_get_d gives an infinity, which mpq_class cannot hold.
  if (!std::isfinite(d)) return sgn(q) > 0 ? DBL_MAX : -INFINITY;
  if (mpq_class(d) > q) d = std::nextafter(d, -INFINITY);
  return d;
}

double toDoubleUp(const mpq_class& q) {
  double d = mpq_get_d(q.get_mpq_t());
  if (!std::isfinite(d)) return sgn(q) > 0 ? INFINITY : -DBL_MAX;
  if (mpq_class(d) < q) d = std::nextafter(d, INFINITY);
  return d;
}

mpq_class pow2(int e) {
  mpz_class p = 1;
  mpz_mul_2exp(p.get_mpz_t(), p.get_mpz_t(), static_cast<unsigned long>(std::abs(e)));
  return e >= 0 ? mpq_class(p) : mpq_class(mpz_class(1), p);
}

std::string exactText(const mpq_class& q) {
  if (q.get_den() == 1) return q.get_num().get_str();
  if (isDyadic(q)) {
    // A dyadic rational has a finite decimal expansion: m / 2^k = m * 5^k / 10^k.
    size_t k = mpz_sizeinbase(q.get_den().get_mpz_t(), 2) - 1;
    mpz_class five;
    mpz_ui_pow_ui(five.get_mpz_t(), 5, k);
    mpz_class scaled = abs(q.get_num()) * five;
    std::string digits = scaled.get_str();
    if (digits.size() <= k) digits = std::string(k - digits.size() + 1, '0') + digits;
    std::string text = digits.substr(0, digits.size() - k) + "." + digits.substr(digits.size() - k);
    return (q < 0 ? "-" : "") + text;
  }
  return q.get_str();
}

} // namespace shiftlaw
