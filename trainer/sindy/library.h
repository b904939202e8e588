// SINDy feature libraries: PySINDy 1.7.5's PolynomialLibrary and FourierLibrary (their order
// and names), explicit term lists ("1,c,s*w,sin(th),cos(2*th)*w"), a Fourier library in the
// angles of (cos_X, sin_X) input pairs, and the seed thesis's (A+B)*C+D "hardware" library for
// comparison. Every feature is a polynomial over the library's variables: the inputs, then the
// functions sin/cos/tanh(k * input) its terms use; a fitted model is a law the compiler takes
// as it is.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace shiftlaw::sindy {

/// c * prod_v var_v^e_v
struct Term {
  double coefficient;
  std::vector<int> exponents; ///< per variable (inputs, then functions)
};

/// function(scale * input): a variable of the library after the inputs.
struct FunctionVar {
  std::string function; ///< "sin", "cos", "tanh"
  size_t input = 0;
  double scale = 1;
  std::string name;    ///< PySINDy's: "sin(th)" (terms), "sin(1 th)" (fourier)
  std::string lawText; ///< for the law file: "sin(th)", "sin(2*th)"
  bool operator==(const FunctionVar& o) const {
    return function == o.function && input == o.input && scale == o.scale;
  }
};

struct Feature {
  std::vector<int> exponents; ///< per variable, for a monomial feature (terms = {1 * it})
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
  /// An explicit list: "1", products of inputs, powers and functions of k * input, e.g.
  /// "1,c,s,w,c*s,s^2*w,sin(th),cos(2*th)*w,tanh(0.5 w)".
  static Library terms(const std::vector<std::string>& inputs, const std::string& list);
  /// PySINDy 1.7.5's FourierLibrary(n_frequencies=K): for k = 1..K, for each input x,
  /// sin(k x) then cos(k x); names "sin(1 x)", "cos(1 x)"; no constant.
  static Library fourier(const std::vector<std::string>& inputs, int frequencies);
  /// For each (cos_X, sin_X) input pair and k = 1..K: sin(k X), cos(k X), frequency-major as
  /// PySINDy's FourierLibrary orders them, as polynomials in the pair (the angle-addition
  /// recurrence; exact integer coefficients). Names "sin(1 th)", "cos(1 th)".
  static Library angles(const std::vector<std::string>& inputs, int frequencies);
  /// The seed thesis's hardware library: every (A + B) * C + D with A, B, D in {1, inputs} and
  /// C an input, identical polynomials once (105 features for 3 inputs). Depth d > 1 nests:
  /// A ranges over depth d - 1 too.
  static Library hardware(const std::vector<std::string>& inputs, int depth);
  /// The features of both, each distinct polynomial once ("LIB1+LIB2", as PySINDy's
  /// library concatenation).
  static Library concat(const Library& a, const Library& b);
  /// "poly:D", "poly:D:nointeraction", "terms:LIST", "fourier:K", "angles:K", "hw:D", or
  /// several joined by '+'; throws UserError otherwise.
  static Library parse(const std::vector<std::string>& inputs, const std::string& spec);

  const std::vector<Feature>& features() const { return features_; }
  size_t size() const { return features_.size(); }
  const std::vector<std::string>& inputs() const { return inputs_; }
  const std::vector<FunctionVar>& functions() const { return functions_; }
  size_t numVars() const { return inputs_.size() + functions_.size(); }
  /// Each variable's name in a law file: the inputs, then "sin(2*th)".
  std::vector<std::string> lawNames() const;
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
  /// The library's variables as columns: the inputs, then each function of its input.
  Eigen::MatrixXd variables(const Eigen::MatrixXd& x) const;
  /// The index of a function variable, added if new (exponent vectors are sized at the end).
  size_t functionIndex(const FunctionVar& f);

  std::vector<std::string> inputs_;
  std::vector<FunctionVar> functions_;
  std::vector<Feature> features_;
};

/// The polynomial sum_f coef_f feature_f, like terms merged (no zero terms), in a fixed order.
std::vector<Term> expand(const Library& library, const Eigen::VectorXd& coef);

/// PySINDy's name of a monomial: "1", "x0", "x0^2 x1".
std::string featureName(const std::vector<int>& exponents, const std::vector<std::string>& inputs);

} // namespace shiftlaw::sindy
