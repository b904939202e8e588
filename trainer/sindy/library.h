// SINDy feature libraries: PySINDy 1.7.5's PolynomialLibrary (its order and names) and
// explicit term lists ("1,c,s,w,c*s,s^2*w"). A feature here is a monomial in the inputs, so a
// fitted model is a polynomial law the compiler can take as it is.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace shiftlaw::sindy {

struct Feature {
  std::vector<int> exponents; ///< per input
  std::string name;           ///< PySINDy's: "1", "x0", "x0^2 x1"
};

class Library {
public:
  /// PolynomialLibrary(degree, include_interaction, include_bias=True): degrees 0..d, within a
  /// degree in combinations_with_replacement order; names join factors with a space.
  static Library polynomial(const std::vector<std::string>& inputs, int degree,
                            bool interaction = true, bool bias = true);
  /// An explicit list: "1", products of inputs and powers, e.g. "1,c,s,w,c*s,s^2*w".
  static Library terms(const std::vector<std::string>& inputs, const std::string& list);
  /// "poly:D", "poly:D:nointeraction" or "terms:LIST"; throws UserError otherwise.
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

/// PySINDy's name of a monomial: "1", "x0", "x0^2 x1".
std::string featureName(const std::vector<int>& exponents, const std::vector<std::string>& inputs);

} // namespace shiftlaw::sindy
