// Sparse multivariate polynomials with exact rational coefficients.
//
// The frontend folds lets, constant divisions and powers exactly here, so that no rounding
// happens before the compiler decides, on purpose, how each coefficient is implemented.
// Terms are kept in graded order (total degree, then variable 0 first), which is PySINDy's
// PolynomialLibrary order: 1, x0, x1, x0^2, x0 x1, x1^2, ...
#pragma once

#include <gmpxx.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shiftlaw {

/// Exponents of each variable, indexed by variable number.
using Monomial = std::vector<uint16_t>;

int degree(const Monomial& m);

/// m / d, for d dividing m.
Monomial quotient(const Monomial& m, const Monomial& d);

/// Calls f(d) for every divisor d of m except 1 (m itself included), in odometer order (the
/// first variable's exponent counts fastest).
template <typename F> void forEachDivisor(const Monomial& m, F&& f) {
  Monomial d(m.size(), 0);
  while (true) {
    size_t i = 0;
    while (i < m.size() && d[i] == m[i])
      d[i++] = 0;
    if (i == m.size()) return;
    ++d[i];
    f(static_cast<const Monomial&>(d));
  }
}

/// Graded order: lower total degree first; within a degree, higher powers of earlier variables
/// first (x0^2 < x0 x1 < x1^2).
struct MonomialOrder {
  bool operator()(const Monomial& a, const Monomial& b) const;
};

/// Renders a monomial as "1", "x", "x^2 y" (PySINDy's naming with a space between factors).
std::string monomialName(const Monomial& m, const std::vector<std::string>& varNames);

/// A polynomial in `numVars` variables with mpq coefficients; zero terms are never stored.
class Polynomial {
public:
  using Terms = std::map<Monomial, mpq_class, MonomialOrder>;

  explicit Polynomial(size_t numVars = 0) : numVars_(numVars) {}
  static Polynomial constant(size_t numVars, const mpq_class& value);
  static Polynomial variable(size_t numVars, size_t index);

  size_t numVars() const { return numVars_; }
  const Terms& terms() const { return terms_; }
  bool isZero() const { return terms_.empty(); }
  int degree() const;
  /// The constant value, if the polynomial has no non-constant term.
  bool isConstant() const;
  mpq_class constantTerm() const;
  mpq_class coefficient(const Monomial& m) const;

  void addTerm(const Monomial& m, const mpq_class& c);
  Polynomial& operator+=(const Polynomial& o);
  Polynomial& operator-=(const Polynomial& o);
  Polynomial operator+(const Polynomial& o) const;
  Polynomial operator-(const Polynomial& o) const;
  Polynomial operator-() const;
  Polynomial operator*(const Polynomial& o) const;
  Polynomial scaled(const mpq_class& c) const;

  /// Substitutes polynomial `values[i]` (all over the same variables) for variable i.
  Polynomial substitute(const std::vector<Polynomial>& values) const;

  /// Exact value at a point.
  mpq_class evaluate(const std::vector<mpq_class>& point) const;

private:
  size_t numVars_;
  Terms terms_;
};

/// Parses a decimal or scientific literal ("0.125", "1e-3", "-2.5E+2") exactly. Returns false
/// on a malformed literal or an exponent beyond +-400.
bool parseExactDecimal(const std::string& text, mpq_class& out);

/// True if q = m * 2^e for integers m, e (a dyadic rational).
bool isDyadic(const mpq_class& q);

/// Lossless conversion of a finite double to a rational.
mpq_class exactFromDouble(double v);

/// The double nearest to q, and the smallest double >= q / <= q.
double toDouble(const mpq_class& q);
double toDoubleUp(const mpq_class& q);
double toDoubleDown(const mpq_class& q);

/// 2^e as a rational, for any integer e.
mpq_class pow2(int e);

/// Shortest exact decimal-or-fraction text of q (e.g. "0.140625", "-1/3").
std::string exactText(const mpq_class& q);

} // namespace shiftlaw
