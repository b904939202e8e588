// SINDy feature libraries: PySINDy 1.7.5's PolynomialLibrary (its order and names), explicit
// term lists ("1,c,s,w,c*s,s^2*w"), a Fourier library in the angles of (cos_X, sin_X) input
// pairs, and the seed thesis's (A+B)*C+D "hardware" library for comparison. Every feature is a
// polynomial in the inputs (most are one monomial), so a fitted model is a polynomial law the
// compiler can take as it is.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace shiftlaw::sindy {

/// c * prod_i x_i^e_i
struct Term {
  double coefficient;
  std::vector<int> exponents; ///< per input
};

struct Feature {
  std::vector<int> exponents; ///< per input, for a monomial feature (terms = {1 * it})
  std::string name;           ///< PySINDy's: "1", "x0", "x0^2 x1"; "cos(2 th)"; "(x + 1)*y + z"
  std::vector<Term> terms;    ///< the feature as a polynomial; more than one: not a monomial
  bool monomial() const { return terms.size() == 1 && terms[0].coefficient == 1; }
  static Feature ofMonomial(std::vector<int> exponents, std::string name);
};

class Library {
public:
  /// PolynomialLibrary(degree, include_interaction, include_bias=True): degrees 0..d, within a
  /// degree in combinations_with_replacement order; names join factors with a space.
  static Library polynomial(const std::vector<std::string>& inputs, int degree,
                            bool interaction = true, bool bias = true);
  /// An explicit list: "1", products of inputs and powers, e.g. "1,c,s,w,c*s,s^2*w".
  static Library terms(const std::vector<std::string>& inputs, const std::string& list);
  /// For each (cos_X, sin_X) input pair and k = 1..K: sin(k X), cos(k X), frequency-major as
  /// PySINDy's FourierLibrary orders them, as polynomials in the pair (the angle-addition
  /// recurrence; exact integer coefficients). Names "sin(1 th)", "cos(1 th)".
  static Library fourier(const std::vector<std::string>& inputs, int frequencies);
  /// The seed thesis's hardware library: every (A + B) * C + D with A, B, D in {1, inputs} and
  /// C an input, identical polynomials once (105 features for 3 inputs). Depth d > 1 nests:
  /// A ranges over depth d - 1 too.
  static Library hardware(const std::vector<std::string>& inputs, int depth);
  /// The features of both, each distinct polynomial once ("LIB1+LIB2", as PySINDy's
  /// library concatenation).
  static Library concat(const Library& a, const Library& b);
  /// "poly:D", "poly:D:nointeraction", "terms:LIST", "fourier:K", "hw:D", or several joined
  /// by '+'; throws UserError otherwise.
  static Library parse(const std::vector<std::string>& inputs, const std::string& spec);

  const std::vector<Feature>& features() const { return features_; }
  size_t size() const { return features_.size(); }
  const std::vector<std::string>& inputs() const { return inputs_; }
  std::vector<std::string> names() const;

  /// Theta: samples x features, from samples x inputs.
  Eigen::MatrixXd evaluate(const Eigen::MatrixXd& x) const;

  /// The redundancy filter students fit with (PySINDy has none; off for parity runs):
  /// 1. exact identities: for each (cos, sin) input pair (cos_X with sin_X), c^2 = 1 - s^2, so
  ///    features with c^2 or higher add nothing on the circle and are dropped;
  /// 2. numerical collinearity: features in library order, each kept only when its column
  ///    keeps more than `tol` (relative) after projecting out the kept ones (a rank-revealing
  ///    QR that prefers the earlier, simpler features).
  Library withoutRedundant(const Eigen::MatrixXd& x, double tol = 1e-9) const;
  /// (cos, sin) input index pairs found by name: cos_th with sin_th, cos with sin.
  std::vector<std::pair<size_t, size_t>> trigPairs() const;

private:
  std::vector<std::string> inputs_;
  std::vector<Feature> features_;
};

/// The polynomial sum_f coef_f feature_f, like terms merged (no zero terms), in a fixed order.
std::vector<Term> expand(const Library& library, const Eigen::VectorXd& coef);

/// PySINDy's name of a monomial: "1", "x0", "x0^2 x1".
std::string featureName(const std::vector<int>& exponents, const std::vector<std::string>& inputs);

} // namespace shiftlaw::sindy
