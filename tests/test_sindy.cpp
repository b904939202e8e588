// SINDy against PySINDy 1.7.5: the golden case of reference/sindy.md to 1e-10, the
// PolynomialLibrary's order and names, and cases with answers derived here by hand.
#include "support/diagnostics.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/optimizers.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace shiftlaw;
using namespace shiftlaw::sindy;

namespace {

/// t = linspace(0, 5, 100); X = [e^t, sin t, cos t]; Y = [x0 + x1, x1 + x2].
void golden(MatrixXd& x, MatrixXd& y) {
  x.resize(100, 3);
  y.resize(100, 2);
  for (int i = 0; i < 100; ++i) {
    double t = 5.0 * i / 99;
    x(i, 0) = std::exp(t), x(i, 1) = std::sin(t), x(i, 2) = std::cos(t);
    y(i, 0) = x(i, 0) + x(i, 1);
    y(i, 1) = x(i, 1) + x(i, 2);
  }
}

void expectCoef(const MatrixXd& got, std::initializer_list<std::initializer_list<double>> want,
                double tol) {
  long t = 0;
  for (const auto& row : want) {
    long f = 0;
    for (double v : row) {
      EXPECT_NEAR(got(t, f), v, tol * std::max(1.0, std::abs(v)))
          << "coef[" << t << "][" << f << "]";
      if (v == 0) EXPECT_EQ(got(t, f), 0.0) << "coef[" << t << "][" << f << "] must be exactly 0";
      ++f;
    }
    ++t;
  }
}

TEST(SindyGolden, StlsqBare) {
  MatrixXd x, y;
  golden(x, y);
  FitOptions o;
  o.unbias = false;
  FitResult r = fit(x, y, o);
  expectCoef(
      r.coef,
      {{0.9999886135143097, 0.998643446136418, 0}, {0, 0.9992050312197888, 0.9990954072141812}},
      1e-10);
  EXPECT_EQ(r.iterations, 2);
}

TEST(SindyGolden, StlsqUnbiased) {
  MatrixXd x, y;
  golden(x, y);
  FitResult r = fit(x, y, FitOptions{});
  expectCoef(r.coef, {{1, 1, 0}, {0, 1, 1}}, 1e-15);
}

TEST(SindyGolden, Sr3L0) {
  MatrixXd x, y;
  golden(x, y);
  FitOptions o;
  o.optimizer = "sr3";
  o.unbias = false;
  FitResult r = fit(x, y, o);
  expectCoef(r.coef, {{1.0, 1.000000000000012, 0}, {0, 0.9999999999999997, 0.9999999999999998}},
             1e-10);
  EXPECT_EQ(r.iterations, 1);
}

TEST(SindyGolden, Sr3L1) {
  MatrixXd x, y;
  golden(x, y);
  FitOptions o;
  o.optimizer = "sr3";
  o.thresholder = "l1";
  o.unbias = false;
  FitResult r = fit(x, y, o);
  expectCoef(
      r.coef,
      {{0.8999773820099384, 0.8972821947059721, 0}, {0, 0.8973599429603956, 0.8977378639253605}},
      1e-10);
  EXPECT_EQ(r.iterations, 4);
}

TEST(SindyGolden, ConstrainedSr3Equality) {
  MatrixXd x, y;
  golden(x, y);
  FitOptions o;
  o.optimizer = "csr3";
  o.constraintLhs = MatrixXd::Zero(2, 6);
  o.constraintLhs(0, 1) = 1;
  o.constraintLhs(1, 4) = 1;
  o.constraintRhs = VectorXd::Constant(2, -1);
  FitResult r = fit(x, y, o);
  expectCoef(r.coef, {{0.98370712469096, -1, 0}, {0, -1, 1.0414073873122336}}, 1e-10);
}

namespace {

/// Exact dyadic inputs over 128 samples, and a target with sin(th), cos(th) and a term the
/// library lacks (thd^2): the golden data of the custom and Fourier cases below.
void customData(MatrixXd& x, VectorXd& y, VectorXd& y2) {
  x.resize(128, 3);
  y.resize(128);
  y2.resize(128);
  for (int k = 0; k < 128; ++k) {
    double th = -3 + 6.0 * k / 128, thd = 2.0 * ((k * 37) % 128) / 128 - 1,
           u = ((k * 91) % 128) / 64.0 - 1;
    x(k, 0) = th, x(k, 1) = thd, x(k, 2) = u;
    y(k) = 0.3 - 0.7 * th + 1.5 * std::sin(th) - 0.9 * std::cos(th) + 0.04 * u + 0.2 * thd * thd;
    y2(k) = 0.5 * std::sin(th) - 0.3 * std::cos(2 * thd) + 0.25 * th + 0.02 * u;
  }
}

} // namespace

// Golden values: PySINDy 1.7.5 itself, on the data of customData (numpy computes the same
// dyadic inputs). The custom library there is
//   GeneralizedLibrary([PolynomialLibrary(degree=1), CustomLibrary([sin, cos])],
//                      inputs_per_library=[[0, 1, 2], [0, 0, 0]])
// whose features are 1, th, thd, u, sin(th), cos(th); fit with SINDy(optimizer=STLSQ(0.1,
// alpha=0.05)).fit(x, x_dot=y, unbias=...).
TEST(SindyGolden, StlsqOnACustomLibraryWithSinAndCos) {
  MatrixXd x;
  VectorXd y, y2;
  customData(x, y, y2);
  Library lib = Library::parse({"th", "thd", "u"}, "terms:1,th,thd,u,sin(th),cos(th)");
  EXPECT_EQ(lib.names(), (std::vector<std::string>{"1", "th", "thd", "u", "sin(th)", "cos(th)"}));
  MatrixXd theta = lib.evaluate(x);
  FitResult unbiased = fit(theta, y, FitOptions{});
  expectCoef(
      unbiased.coef,
      {{0.3662591712039123, -0.7031999913435613, 0, 0, 1.505725851808691, -0.8992675861989354}},
      1e-8);
  FitOptions bare;
  bare.unbias = false;
  expectCoef(
      fit(theta, y, bare).coef,
      {{0.36611449610207036, -0.7016998332087897, 0, 0, 1.5016305523344282, -0.8985806722934943}},
      1e-8);
}

// PySINDy 1.7.5: FourierLibrary(n_frequencies=2) on (th, thd), STLSQ(0.1, alpha=0.05), unbias.
TEST(SindyGolden, FourierLibraryOrderNamesAndFit) {
  MatrixXd x;
  VectorXd y, y2;
  customData(x, y, y2);
  MatrixXd angles = x.leftCols(2);
  Library lib = Library::parse({"th", "thd"}, "fourier:2");
  EXPECT_EQ(lib.names(),
            (std::vector<std::string>{"sin(1 th)", "cos(1 th)", "sin(1 thd)", "cos(1 thd)",
                                      "sin(2 th)", "cos(2 th)", "sin(2 thd)", "cos(2 thd)"}));
  EXPECT_EQ(lib.lawNames()[2 + 4], "sin(2*th)");
  FitResult r = fit(lib.evaluate(angles), y2, FitOptions{});
  expectCoef(r.coef,
             {{0.9948027989585646, 0, 0.2462849205700245, 0, -0.24154098765768212, 0,
               -0.15889964875185128, -0.29542974275537076}},
             1e-8);
}

TEST(SindyLibrary, FunctionTermsParseAndJoinOtherLibraries) {
  Library lib = Library::parse({"th", "w"}, "terms:sin(th)*w,cos(2*th),tanh(0.5 w)^2,th");
  EXPECT_EQ(lib.names(),
            (std::vector<std::string>{"w sin(th)", "cos(2 th)", "tanh(0.5 w)^2", "th"}));
  ASSERT_EQ(lib.functions().size(), 3u);
  MatrixXd x(1, 2);
  x << 0.5, -1.5;
  MatrixXd theta = lib.evaluate(x);
  EXPECT_DOUBLE_EQ(theta(0, 0), std::sin(0.5) * -1.5);
  EXPECT_DOUBLE_EQ(theta(0, 1), std::cos(1.0));
  EXPECT_DOUBLE_EQ(theta(0, 2), std::tanh(-0.75) * std::tanh(-0.75));
  // Joined with a library of other functions, each function is one variable.
  Library both = Library::parse({"th", "w"}, "fourier:1+terms:1,sin(th)*w");
  EXPECT_EQ(both.functions().size(), 4u); // sin th, cos th, sin w, cos w
  EXPECT_EQ(both.size(), 6u);
  EXPECT_THROW(Library::parse({"th"}, "terms:exp(th)"), UserError);
  EXPECT_THROW(Library::parse({"th"}, "terms:sin(q)"), UserError);
  EXPECT_THROW(Library::parse({"th"}, "terms:sin(th),sin(1*th)"), UserError); // listed twice
}

TEST(SindyLibrary, PolynomialOrderAndNames) {
  Library l2 = Library::polynomial({"x0", "x1", "x2"}, 2);
  EXPECT_EQ(l2.names(), (std::vector<std::string>{"1", "x0", "x1", "x2", "x0^2", "x0 x1", "x0 x2",
                                                  "x1^2", "x1 x2", "x2^2"}));
  Library l3 = Library::polynomial({"x0", "x1", "x2"}, 3);
  std::vector<std::string> all = l3.names();
  std::vector<std::string> cubic(all.begin() + 10, all.end());
  EXPECT_EQ(cubic, (std::vector<std::string>{"x0^3", "x0^2 x1", "x0^2 x2", "x0 x1^2", "x0 x1 x2",
                                             "x0 x2^2", "x1^3", "x1^2 x2", "x1 x2^2", "x2^3"}));
  Library nx = Library::polynomial({"x0", "x1", "x2"}, 3, false);
  EXPECT_EQ(nx.names(), (std::vector<std::string>{"1", "x0", "x1", "x2", "x0^2", "x1^2", "x2^2",
                                                  "x0^3", "x1^3", "x2^3"}));
  // The number of monomials of degree <= d in n variables is C(n + d, d).
  EXPECT_EQ(Library::polynomial({"a", "b", "c", "d"}, 4).size(), 70u);
}

TEST(SindyLibrary, ExplicitTermsAndEvaluation) {
  Library l = Library::terms({"c", "s", "w"}, "1,c,s*w,s^2*w, c * c");
  EXPECT_EQ(l.names(), (std::vector<std::string>{"1", "c", "s w", "s^2 w", "c^2"}));
  MatrixXd x(1, 3);
  x << 2, 3, 5;
  MatrixXd theta = l.evaluate(x);
  EXPECT_EQ(theta(0, 0), 1);
  EXPECT_EQ(theta(0, 1), 2);
  EXPECT_EQ(theta(0, 2), 15);
  EXPECT_EQ(theta(0, 3), 45);
  EXPECT_EQ(theta(0, 4), 4);
  EXPECT_THROW(Library::terms({"c"}, "c,q"), UserError);
  EXPECT_THROW(Library::terms({"c"}, "c,c"), UserError);
  EXPECT_THROW(Library::parse({"c"}, "poly:x"), UserError);
}

// Exact data y = 2 - 3 x + 0.5 x^3 on a grid: every optimizer with unbias recovers it, and
// STLSQ drops the absent x^2 term (its ridge value is far below the threshold).
TEST(SindyOwn, RecoversAnExactCubic) {
  MatrixXd x(41, 1), y(41, 1);
  for (int i = 0; i < 41; ++i) {
    x(i, 0) = -2 + 0.1 * i;
    y(i, 0) = 2 - 3 * x(i, 0) + 0.5 * std::pow(x(i, 0), 3);
  }
  MatrixXd theta = Library::polynomial({"x"}, 3).evaluate(x);
  for (std::string opt : {"stlsq", "sr3"}) {
    FitOptions o;
    o.optimizer = opt;
    FitResult r = fit(theta, y, o);
    EXPECT_NEAR(r.coef(0, 0), 2, 1e-12) << opt;
    EXPECT_NEAR(r.coef(0, 1), -3, 1e-12) << opt;
    EXPECT_EQ(r.coef(0, 2), 0) << opt;
    EXPECT_NEAR(r.coef(0, 3), 0.5, 1e-12) << opt;
  }
}

// Lasso on orthonormal columns has the closed form w = soft(X^T y / n, alpha) (scaled by n):
// with X^T X = n I, the objective separates per coordinate.
TEST(SindyOwn, LassoOnOrthogonalColumnsIsSoftThresholding) {
  const int n = 4;
  MatrixXd x(n, 2), y(n, 1);
  x << 1, 1, 1, -1, -1, 1, -1, -1; // columns orthogonal, each of squared norm 4
  y << 3, 1, -1, 0.5;
  FitOptions o;
  o.optimizer = "lasso";
  o.alpha = 0.2;
  o.tol = 1e-10;
  o.unbias = false;
  FitResult r = fit(x, y, o);
  for (int j = 0; j < 2; ++j) {
    double z = x.col(j).dot(y.col(0)) / n;
    double expected = (z > 0 ? 1 : -1) * std::max(std::abs(z) - 0.2, 0.0);
    EXPECT_NEAR(r.coef(0, j), expected, 1e-9) << j;
  }
}

// Duplicate columns (rank deficient): lstsq gives numpy's minimum-norm split, 1/2 each.
TEST(SindyOwn, MinimumNormLeastSquares) {
  MatrixXd a(3, 2), b(3, 1);
  a << 1, 1, 2, 2, 3, 3;
  b << 2, 4, 6;
  MatrixXd w = lstsq(a, b);
  EXPECT_NEAR(w(0, 0), 1, 1e-12);
  EXPECT_NEAR(w(1, 0), 1, 1e-12);
}

} // namespace

#include "compiler/driver/compile.h"
#include "support/run.h"
#include "trainer/sindy/distill.h"
#include "trainer/sindy/quantize.h"
#include "trainer/sindy/refine.h"
#include "trainer/sindy/saturation.h"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

// On the unit circle c^2 = 1 - s^2: the filter drops every feature with c^2, and a duplicated
// direction (here w and 2w through a linear input) is found numerically.
TEST(SindyRedundancy, DropsIdentitiesAndCollinearColumns) {
  const int n = 200;
  MatrixXd x(n, 3);
  for (int i = 0; i < n; ++i) {
    double th = 0.05 * i;
    x(i, 0) = std::cos(th), x(i, 1) = std::sin(th), x(i, 2) = std::sin(3 * th) + 0.1 * i;
  }
  Library full = Library::polynomial({"cos_th", "sin_th", "w"}, 3);
  Library kept = full.withoutRedundant(x);
  for (const auto& f : kept.features())
    EXPECT_LT(f.exponents[0], 2) << f.name;
  EXPECT_EQ(kept.size(), 16u); // 20 monomials minus c^2, c^2 s, c^2 w, c^3
  // Theta of the kept features has full column rank; the full one does not.
  Eigen::ColPivHouseholderQR<MatrixXd> qrKept(kept.evaluate(x)), qrFull(full.evaluate(x));
  EXPECT_EQ(qrKept.rank(), static_cast<long>(kept.size()));
  EXPECT_LT(qrFull.rank(), static_cast<long>(full.size()));

  MatrixXd y(n, 2); // a copy of an input under another name: exactly collinear
  y.col(0) = x.col(2);
  y.col(1) = x.col(2);
  Library twins = Library::terms({"a", "b"}, "1,a,b").withoutRedundant(y);
  EXPECT_EQ(twins.names(), (std::vector<std::string>{"1", "a"}));
}

// y = 0.7 a + 0.7 b with b close to a: rounding both to SBQ (0.75) leaves 0.1 (a + b) of error;
// QAT quantises one, refits the other against the rest (about 0.65, so 0.625): far closer.
TEST(SindyQuantization, QatBeatsPtqOnCorrelatedFeatures) {
  const int n = 400;
  MatrixXd theta(n, 2), y(n, 1);
  for (int i = 0; i < n; ++i) {
    double a = std::sin(0.1 * i), b = a + 0.05 * std::cos(0.37 * i);
    theta(i, 0) = a, theta(i, 1) = b;
    y(i, 0) = 0.7 * a + 0.7 * b;
  }
  MatrixXd coef(1, 2);
  coef << 0.7, 0.7;
  Quantizer sbq = Quantizer::parse("sbq", Quantizer::Flag::Quant);
  MatrixXd ptq = quantizeAll(coef, sbq), qat = qatRefit(theta, y, coef, sbq);
  EXPECT_EQ(ptq(0, 0), 0.75);
  EXPECT_EQ(ptq(0, 1), 0.75);
  auto mse = [&](const MatrixXd& c) { return (theta * c.transpose() - y).squaredNorm() / n; };
  EXPECT_LT(mse(qat), 0.25 * mse(ptq));
  for (long f = 0; f < 2; ++f)
    EXPECT_EQ(sbq(qat(0, f)), qat(0, f)); // on the grid
}

TEST(SindyQuantization, ParsesTheQuantizers) {
  EXPECT_EQ(Quantizer::parse("sbq", Quantizer::Flag::Quant)(0.140), 0.140625); // 2^-3 + 2^-6
  EXPECT_EQ(Quantizer::parse("sbq:-2:1", Quantizer::Flag::Quant)(0.140),
            0.25); // the smallest is 2^-2
  EXPECT_EQ(Quantizer::parse("csd:1", Quantizer::Flag::Quant)(0.3), 0.25);
  EXPECT_EQ(Quantizer::parse("fixed:2", Quantizer::Flag::Quant)(0.3), 0.25);
  EXPECT_THROW(Quantizer::parse("sbq:3:1", Quantizer::Flag::Quant), UserError);
  EXPECT_THROW(Quantizer::parse("float", Quantizer::Flag::Quant), UserError);
}

namespace fs = std::filesystem;
using shiftlaw::testing::binary;
using shiftlaw::testing::run;
using shiftlaw::testing::RunResult;
using shiftlaw::testing::scratchDir;

/// `shiftlaw distill --data DIR/data.csv ARGS --json DIR/fit.json`: the JSON it wrote.
nlohmann::json distillJson(const fs::path& dir, const std::string& args) {
  RunResult r = run(binary() + " distill --data " + (dir / "data.csv").string() + " " + args +
                    " --json " + (dir / "fit.json").string());
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(shiftlaw::testing::readFile(dir / "fit.json"));
}

// distill end to end: exact data from a known SBQ law, recovered exactly, written as a law
// that compiles; the JSON holds the contract keys.
TEST(SindyDistill, RecoversAKnownLawAndWritesIt) {
  fs::path dir = scratchDir("distill");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,step,x,y,u\n";
    for (int e = 0; e < 10; ++e)
      for (int k = 0; k < 30; ++k) {
        double x = std::sin(0.3 * k + e), y = std::cos(0.17 * k * (e + 1));
        csv << e << "," << k << "," << fmt::format("{}", x) << "," << fmt::format("{}", y) << ","
            << fmt::format("{}", 0.5 - 1.25 * x + 0.375 * x * y - 0.0625 * y * y * y) << "\n";
      }
  }
  RunResult r =
      run(binary() + " distill --data " + (dir / "data.csv").string() +
          " --inputs x,y --targets u --library poly:3 --threshold 0.05 --quant sbq --out " +
          (dir / "s.law").string() + " --json " + (dir / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::string law = shiftlaw::testing::readFile(dir / "s.law");
  EXPECT_NE(law.find("u = 0.5 - 1.25*x + 0.375*x*y - 0.0625*y^3"), std::string::npos) << law;
  auto j = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "s.json"));
  EXPECT_EQ(j["targets"], nlohmann::json({"u"}));
  EXPECT_EQ(j["features"][0], "1");
  EXPECT_EQ(j["nonzeros"], 4);
  EXPECT_EQ(j["samples"]["test"], 60); // 2 of 10 episodes held out
  EXPECT_LT(j["test_mse"].get<double>(), 1e-20);
  RunResult c = run(binary() + " compile " + (dir / "s.law").string() + " --out " +
                    (dir / "design").string());
  EXPECT_EQ(c.status, 0) << c.out;
}

TEST(SindyDistill, ReproducesPySindyOnACustomLibraryAndTheLawCompiles) {
  fs::path dir = scratchDir("distill-custom");
  fs::create_directories(dir);
  MatrixXd x;
  VectorXd y, y2;
  customData(x, y, y2);
  {
    std::ofstream csv(dir / "data.csv"); // no episode column: every row is fitted
    csv << "th,thd,u,y\n";
    for (long k = 0; k < x.rows(); ++k)
      csv << fmt::format("{},{},{},{}\n", x(k, 0), x(k, 1), x(k, 2), y(k));
  }
  RunResult r = run(binary() + " distill --data " + (dir / "data.csv").string() +
                    " --inputs th,thd,u --targets y --keep-redundant --threshold 0.1"
                    " --library 'terms:1,th,thd,u,sin(th),cos(th)' --out " +
                    (dir / "s.law").string() + " --json " + (dir / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "s.json"));
  std::vector<double> want = {0.3662591712039123, -0.7031999913435613, 0, 0,
                              1.505725851808691,  -0.8992675861989354};
  auto got = j["float_coefficients"][0].get<std::vector<double>>();
  ASSERT_EQ(got.size(), want.size());
  for (size_t f = 0; f < want.size(); ++f)
    EXPECT_NEAR(got[f], want[f], 1e-8) << j["features"][f];
  std::string law = shiftlaw::testing::readFile(dir / "s.law");
  EXPECT_NE(law.find("sin(th)"), std::string::npos) << law;
  RunResult c =
      run(binary() + " compile " + (dir / "s.law").string() + " --out " + (dir / "d").string());
  EXPECT_EQ(c.status, 0) << c.out;
}

TEST(SindyDistill, BadDataNamesTheCell) {
  fs::path dir = scratchDir("distill-bad");
  fs::create_directories(dir);
  std::ofstream(dir / "bad.csv") << "x,u\n1,2\n3,oops\n";
  RunResult r =
      run(binary() + " distill --data " + (dir / "bad.csv").string() + " --inputs x --targets u");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("bad.csv:3:3"), std::string::npos) << r.out;
  RunResult missing =
      run(binary() + " distill --data " + (dir / "bad.csv").string() + " --inputs q --targets u");
  EXPECT_EQ(missing.status, 2) << missing.out;
}

} // namespace

namespace {

// --grid ranks candidates by their closed-loop return in fixed point: on data from a known
// polynomial controller (a PD law on pendulum states), the winner does as well as that law.
TEST(SindySearch, RanksByClosedLoopReturn) {
  fs::path dir = scratchDir("distill-search");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,step,cos_th,sin_th,thdot,torque\n";
    for (int e = 0; e < 20; ++e)
      for (int k = 0; k < 50; ++k) {
        double th = std::sin(0.7 * k + e) * 3, w = 6 * std::cos(0.31 * k * (e + 1));
        double u = -1.5 * std::sin(th) - 0.375 * w;
        csv << e << "," << k << "," << fmt::format("{},{},{},{}", std::cos(th), std::sin(th), w, u)
            << "\n";
      }
  }
  std::ofstream(dir / "pd.law") << "input c in [-1, 1]\ninput s in [-1, 1]\ninput w in [-8, 8]\n"
                                   "output u in [-2, 2]\nu = -1.5*s - 0.375*w\n";
  RunResult ref = run(binary() + " eval --env pendulum --law " + (dir / "pd.law").string() +
                      " --mode fixed --seeds 0..19 --json " + (dir / "pd.json").string());
  ASSERT_EQ(ref.status, 0) << ref.out;
  double pd = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "pd.json"))["mean"];
  RunResult r = run(binary() + " distill --data " + (dir / "data.csv").string() +
                    " --inputs cos_th,sin_th,thdot --targets torque --env pendulum --quant sbq "
                    "--grid students --eval-seeds 0..19 --max-terms 16 --out " +
                    (dir / "best.law").string() + " --table " + (dir / "table.md").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::string table = shiftlaw::testing::readFile(dir / "table.md");
  // Rows come best first: the returns in the last column never increase.
  std::istringstream rows(table);
  std::string line;
  double previous = 1e300;
  int ranked = 0;
  while (std::getline(rows, line)) {
    if (line.rfind("| ", 0) != 0 || line.find("rank") != std::string::npos) continue;
    std::string last = line.substr(line.rfind('|', line.size() - 2) + 1);
    char* end = nullptr;
    double ret = std::strtod(last.c_str(), &end);
    if (end == last.c_str()) continue; // a failed candidate (reason instead of a number)
    EXPECT_LE(ret, previous + 1e-9) << line;
    previous = ret;
    ++ranked;
  }
  EXPECT_GE(ranked, 10);
  RunResult best = run(binary() + " eval --env pendulum --law " + (dir / "best.law").string() +
                       " --mode fixed --seeds 0..19 --json " + (dir / "best.json").string());
  ASSERT_EQ(best.status, 0) << best.out;
  double mean = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "best.json"))["mean"];
  EXPECT_GE(mean, pd - 1.0) << shiftlaw::testing::readFile(dir / "best.law");
}

} // namespace

namespace {

// The compiler's cost of each feature: x^2 z needs 2 multiplies, x y 1, linear terms none.
TEST(SindyCost, FeatureMultipliesComeFromTheCompiler) {
  Library l = Library::terms({"x", "y", "z"}, "1,x,x*y,x^2*z,x^4");
  EXPECT_EQ(featureMultiplies(l), (std::vector<int>{0, 0, 1, 2, 2}));
}

// y = 0.5 x + 0.15 x^2 z: at threshold 0.1 both terms survive; with the hardware-cost
// regulariser (weight 1), x^2 z's threshold is 0.3 and it must go, while x stays.
TEST(SindyCost, CostlyTermsMustEarnMore) {
  fs::path dir = scratchDir("distill-cost");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,x,z,u\n";
    for (int i = 0; i < 400; ++i) {
      double x = std::sin(0.05 * i), z = std::cos(0.031 * i);
      csv << i / 40 << "," << fmt::format("{},{},{}", x, z, 0.5 * x + 0.15 * x * x * z) << "\n";
    }
  }
  auto fitWith = [&](const std::string& extra) {
    return distillJson(dir, "--inputs x,z --targets u --library terms:\"x,x^2*z\" --no-unbias " +
                                extra)["coefficients"][0];
  };
  auto plain = fitWith("--threshold 0.1");
  EXPECT_NEAR(plain[0].get<double>(), 0.5, 1e-2);
  EXPECT_NE(plain[1].get<double>(), 0.0);
  auto weighted = fitWith("--threshold 0.1 --cost-weight 1");
  EXPECT_NE(weighted[0].get<double>(), 0.0);
  EXPECT_EQ(weighted[1].get<double>(), 0.0);
}

} // namespace

namespace {

// One constant feature, y = {0.2, 1, 1} with the upper bound 1: the censored loss is
// (c - 0.2)^2 + 2 max(0, 1 - c)^2, minimised (derivative 2(c - 0.2) - 4(1 - c) = 0) at
// c = 11/15 < 1, so both censored rows stay in the fit and pull like targets at the bound.
TEST(SindySaturation, CensoredRowsPullOnlyWhileUnsatisfied) {
  SaturationOptions o;
  o.lo = -1, o.hi = 1, o.margin = 0;
  RowFit ls = [](const MatrixXd& a, const VectorXd& b) -> VectorXd { return lstsq(a, b); };
  MatrixXd ones = MatrixXd::Ones(3, 1);
  SaturatedFit f = fitSaturated(ones, VectorXd{{0.2, 1.0, 1.0}}, o, ls);
  EXPECT_NEAR(f.coef(0), 11.0 / 15.0, 1e-12);
  EXPECT_TRUE(f.converged);
  // y = 0.2 + 0.5 x at x = 0, 1 (inside the range), and a saturated row at x = 2, where that
  // line predicts 1.2 >= 1: the row is satisfied and leaves, and the fit is the exact line.
  MatrixXd theta{{1, 0}, {1, 1}, {1, 2}};
  SaturatedFit h = fitSaturated(theta, VectorXd{{0.2, 0.7, 1.0}}, o, ls);
  EXPECT_NEAR(h.coef(0), 0.2, 1e-12);
  EXPECT_NEAR(h.coef(1), 0.5, 1e-12);
  EXPECT_EQ(h.activeRows, 2);
  EXPECT_NEAR(h.loss, 0.0, 1e-24);
  // Plain least squares on the same rows bends the line toward the censored row.
  VectorXd plain = lstsq(theta, VectorXd{{0.2, 0.7, 1.0}});
  EXPECT_GT(std::abs(plain(1) - 0.5), 0.05);
}

// A saturating teacher, u = clamp(-10 s - 2 w, -2, 2) (a high-gain PD, saturated on most
// rows): the saturation-aware fit recovers the gains exactly, and SBQ holds them exactly
// (-10 = -8 - 2); a plain fit of the same library cannot (it flattens the slope).
TEST(SindySaturation, RecoversASaturatingTeacher) {
  fs::path dir = scratchDir("distill-saturation");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,cos_th,sin_th,thdot,torque\n";
    for (int e = 0; e < 10; ++e)
      for (int k = 0; k < 60; ++k) {
        double th = 2.5 * std::sin(0.21 * k + e), w = 3 * std::cos(0.13 * k * (e + 1));
        double u = std::clamp(-10 * std::sin(th) - 2 * w, -2.0, 2.0);
        csv << e << "," << fmt::format("{},{},{},{}", std::cos(th), std::sin(th), w, u) << "\n";
      }
  }
  auto fitWith = [&](const std::string& extra) {
    return distillJson(dir, "--inputs cos_th,sin_th,thdot --targets torque --env pendulum "
                            "--library terms:\"sin_th,thdot\" --threshold 0.01 --quant sbq --out " +
                                (dir / "s.law").string() + " " + extra);
  };
  nlohmann::json aware = fitWith("--saturation-aware --saturation-margin 0");
  EXPECT_NEAR(aware["float_coefficients"][0][0].get<double>(), -10, 1e-9);
  EXPECT_NEAR(aware["float_coefficients"][0][1].get<double>(), -2, 1e-9);
  EXPECT_EQ(aware["coefficients"][0][0].get<double>(), -10);
  EXPECT_EQ(aware["coefficients"][0][1].get<double>(), -2);
  EXPECT_LT(aware["mse"].get<double>(), 1e-18);
  EXPECT_TRUE(aware["saturation"][0]["converged"].get<bool>());
  EXPECT_NE(shiftlaw::testing::readFile(dir / "s.law").find("torque = -10*sin_th - 2*thdot"),
            std::string::npos);
  nlohmann::json plain = fitWith("");
  EXPECT_GT(std::abs(plain["float_coefficients"][0][0].get<double>() + 10), 1.0);
  RunResult noEnv = run(binary() + " distill --data " + (dir / "data.csv").string() +
                        " --inputs sin_th,thdot --targets torque --saturation-aware");
  EXPECT_EQ(noEnv.status, 2) << noEnv.out;
  EXPECT_NE(noEnv.out.find("--env"), std::string::npos) << noEnv.out;
}

} // namespace

namespace {

// ConstrainedSR3 with bounds and inequalities (NLopt SLSQP in the w-step). At SR3's fixed
// point u = w the proximal term has zero gradient, so the answer is the constrained least-
// squares optimum: y = 3x under c <= 2 gives c = 2; y = a + b on orthogonal, equally long
// columns under c_a + c_b <= 1 gives (1/2, 1/2), and under c_a <= 1/4 as well, (1/4, 3/4).
TEST(SindyConstrained, BoundsAndInequalitiesThroughSlsqp) {
  const int n = 64;
  MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = std::cos(2 * M_PI * i / n); // orthogonal columns of equal norm
    x(i, 1) = std::sin(2 * M_PI * i / n);
  }
  FitOptions o;
  o.optimizer = "csr3";
  o.threshold = 1e-6;
  o.maxIter = 500;
  o.tol = 1e-12;
  o.lowerBounds = MatrixXd::Constant(1, 1, -2);
  o.upperBounds = MatrixXd::Constant(1, 1, 2);
  FitResult one = fit(x.col(0), 3 * x.col(0), o);
  EXPECT_NEAR(one.coef(0, 0), 2.0, 1e-7);
  o.lowerBounds.resize(0, 0);
  o.upperBounds.resize(0, 0);
  o.inequalityLhs = MatrixXd{{1, 1}};
  o.inequalityRhs = VectorXd{{1}};
  VectorXd y = x.col(0) + x.col(1);
  FitResult sum = fit(x, y, o);
  EXPECT_NEAR(sum.coef(0, 0), 0.5, 1e-6);
  EXPECT_NEAR(sum.coef(0, 1), 0.5, 1e-6);
  o.lowerBounds = MatrixXd::Constant(1, 2, -10);
  o.upperBounds = MatrixXd{{0.25, 10}};
  FitResult both = fit(x, y, o);
  EXPECT_NEAR(both.coef(0, 0), 0.25, 1e-6);
  EXPECT_NEAR(both.coef(0, 1), 0.75, 1e-6);
  // Under normalize_columns the bound still holds for the law's coefficient.
  o.normalizeColumns = true;
  FitResult normalized = fit(x, y, o);
  EXPECT_NEAR(normalized.coef(0, 0), 0.25, 1e-6);
  // Contradictory constraints are an error, not a silently violated answer.
  o.inequalityLhs = MatrixXd{{-1, 0}};
  o.inequalityRhs = VectorXd{{-1}}; // c_a >= 1, but c_a <= 1/4
  EXPECT_THROW(fit(x, y, o), UserError);
}

// --bound from the command line keeps every coefficient inside the SBQ magnitude 12.
TEST(SindyConstrained, BoundFlagKeepsCoefficientsInRange) {
  fs::path dir = scratchDir("distill-bound");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,x,u\n";
    for (int i = 0; i < 200; ++i) {
      double x = std::sin(0.07 * i);
      csv << i / 20 << "," << fmt::format("{},{}", x, 20 * x) << "\n";
    }
  }
  auto fitWith = [&](const std::string& extra) {
    return distillJson(dir,
                       "--inputs x --targets u --library terms:x --optimizer csr3 --threshold 1e-6 "
                       "--max-iter 500 " +
                           extra);
  };
  EXPECT_NEAR(fitWith("")["coefficients"][0][0].get<double>(), 20, 1e-3);
  EXPECT_NEAR(fitWith("--bound '*=-12:12'")["coefficients"][0][0].get<double>(), 12, 1e-6);
  RunResult bad = run(binary() + " distill --data " + (dir / "data.csv").string() +
                      " --inputs x --targets u --library terms:x --bound x=3");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("TERM=LO:HI"), std::string::npos) << bad.out;
}

} // namespace

namespace {

// The closed-loop objective is the plant's return: zero torque over seeds 0..999 averages
// -1210.1 (derived from environments.md; the plants tests pin it too).
TEST(SindyRefine, ObjectiveIsThePlantsReturn) {
  Library l = Library::terms({"cos_th", "sin_th", "thdot"}, "sin_th");
  std::vector<uint64_t> seeds;
  for (uint64_t s = 0; s < 1000; ++s)
    seeds.push_back(s);
  std::vector<std::pair<double, double>> in{{-1, 1}, {-1, 1}, {-8, 8}}, out{{-2, 2}};
  EXPECT_NEAR(polynomialScore(sim::EnvId::Pendulum, l, MatrixXd::Zero(1, 1), in, out, seeds, 2),
              -1210.1, 0.05);
}

// From a detuned energy-pumping law (gains a twentieth of what swings the pendulum up), the
// refinement on training seeds finds a swing-up; quantised, every coefficient is an SBQ value
// inside the range, and the same inputs give the same coefficients.
TEST(SindyRefine, FindsASwingUpAndEndsOnTheSbqGrid) {
  Library l = Library::terms({"cos_th", "sin_th", "thdot"}, "sin_th,thdot,thdot^3,cos_th*thdot");
  MatrixXd start{{-0.35, 0.75, -0.025, -0.75}}; // 1/20 of u = -7 s + 15 w - w^3/2 - 15 c w
  std::vector<std::pair<double, double>> in{{-1, 1}, {-1, 1}, {-8, 8}}, out{{-2, 2}};
  RefineOptions o;
  for (uint64_t s = 1000; s < 1030; ++s)
    o.seeds.push_back(s);
  o.globalEvaluations = 1500;
  o.localEvaluations = 300;
  o.quant = Quantizer::parse("sbq:-6:7", Quantizer::Flag::Quant);
  o.threads = 2;
  RefineResult r = refineClosedLoop(l, start, in, out, o);
  EXPECT_LT(r.before, -400);     // the detuned law does not swing up
  EXPECT_GT(r.afterFloat, -250); // the refined one does
  EXPECT_GT(r.after, r.before + 200);
  for (long f = 0; f < 4; ++f) {
    double c = r.coef(0, f);
    EXPECT_EQ(o.quant(c), c) << "coefficient " << f << " is not an SBQ value";
    EXPECT_LE(std::abs(c), 192.0);
  }
  RefineResult again = refineClosedLoop(l, start, in, out, o);
  EXPECT_EQ(again.coef, r.coef);
  EXPECT_EQ(again.after, r.after);
}

} // namespace

namespace {

// The Fourier library's features are sin(k th) and cos(k th) as polynomials in (cos_th,
// sin_th): on the circle they equal libm's values; order and names follow PySINDy's
// FourierLibrary (frequency-major, sin before cos).
TEST(SindyLibrary, FourierFeaturesAreTheAnglesMultiples) {
  Library l = Library::angles({"cos_th", "sin_th", "w"}, 5);
  ASSERT_EQ(l.size(), 10u);
  EXPECT_EQ(l.names()[0], "sin(1 th)");
  EXPECT_EQ(l.names()[1], "cos(1 th)");
  EXPECT_EQ(l.names()[9], "cos(5 th)");
  MatrixXd x(50, 3);
  for (int i = 0; i < 50; ++i) {
    double th = -3.1 + 0.126 * i;
    x(i, 0) = std::cos(th), x(i, 1) = std::sin(th), x(i, 2) = 0.3 * i;
  }
  MatrixXd theta = l.evaluate(x);
  for (int i = 0; i < 50; ++i) {
    double th = -3.1 + 0.126 * i;
    for (int k = 1; k <= 5; ++k) {
      EXPECT_NEAR(theta(i, 2 * (k - 1)), std::sin(k * th), 1e-12) << k;
      EXPECT_NEAR(theta(i, 2 * (k - 1) + 1), std::cos(k * th), 1e-12) << k;
    }
  }
  EXPECT_THROW(Library::angles({"x", "y"}, 2), UserError); // no (cos_X, sin_X) pair
  // Concatenation keeps each polynomial once: poly:1's cos_th and sin_th are sin/cos(1 th).
  Library both = Library::parse({"cos_th", "sin_th", "w"}, "angles:1+poly:1");
  EXPECT_EQ(both.names(), (std::vector<std::string>{"sin(1 th)", "cos(1 th)", "1", "w"}));
}

// The thesis's hardware library at depth 1: every (A + B) C + D is of degree <= 2, so for 3
// inputs its columns span only the 10 monomials of degree <= 2 (reference/seed-pipeline.md),
// and a feature evaluates as written.
TEST(SindyLibrary, HardwareLibrarySpansTheQuadratics) {
  Library l = Library::hardware({"x", "y", "z"}, 1);
  EXPECT_EQ(l.size(), 105u); // 120 (A <= B) x C x D choices, 15 of them the same polynomial
  MatrixXd x(200, 3);
  for (int i = 0; i < 200; ++i)
    x(i, 0) = std::sin(0.37 * i), x(i, 1) = std::cos(0.11 * i), x(i, 2) = std::sin(0.05 * i + 1);
  MatrixXd theta = l.evaluate(x);
  Eigen::ColPivHouseholderQR<MatrixXd> qr(theta);
  EXPECT_EQ(qr.rank(), 10);
  std::vector<std::string> names = l.names();
  auto it = std::find(names.begin(), names.end(), "(x + y)*z + 1");
  ASSERT_NE(it, names.end());
  long f = it - names.begin();
  for (int i = 0; i < 200; ++i)
    EXPECT_NEAR(theta(i, f), (x(i, 0) + x(i, 1)) * x(i, 2) + 1, 1e-14); // expanded: x z + y z + 1
  // Its DSP cost: x z and y z, two multiplies.
  Library one = Library::parse({"x", "y", "z"}, "hw:1");
  EXPECT_EQ(featureMultiplies(one)[static_cast<size_t>(f)], 2);
}

// A polynomial feature reaches the law as one group under its coefficient, and compiles.
TEST(SindyLibrary, PolynomialFeaturesBecomeGroupsInTheLaw) {
  Library l = Library::angles({"cos_th", "sin_th"}, 2);
  MatrixXd coef = MatrixXd::Zero(1, 4);
  coef(0, 3) = 0.5; // cos(2 th)
  std::string law = lawText(l, coef, {"u"}, {{-1, 1}, {-1, 1}}, {{-2, 2}}, "");
  EXPECT_NE(law.find("u = 0.5*(-sin_th^2 + cos_th^2)"), std::string::npos) << law;
  std::vector<Term> e = expand(l, coef.row(0).transpose());
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NO_THROW(compileLawText("student.law", law, CompileOptions{}));
}

} // namespace

namespace {

// K-fold by episode: four episodes with constant targets 1, 2, 3, 4 and a constant model.
// Each fold fits the mean of the other three, so the held-out MSEs are (1 - 3)^2 = 4,
// (2 - 8/3)^2 = 4/9, (3 - 7/3)^2 = 4/9 and (4 - 2)^2 = 4.
TEST(SindyDistill, KFoldHoldsOutWholeEpisodes) {
  fs::path dir = scratchDir("distill-kfold");
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,x,u\n";
    for (int e = 0; e < 4; ++e)
      for (int k = 0; k < 10; ++k)
        csv << e << "," << fmt::format("{}", 0.1 * k) << "," << e + 1 << "\n";
  }
  nlohmann::json j = distillJson(
      dir, "--inputs x --targets u --library terms:1 --threshold 0.01 --test-fraction 0 --folds 4");
  const auto& cv = j["cross_validation"];
  ASSERT_EQ(cv["test_mse"].size(), 4u);
  const double want[] = {4, 4.0 / 9, 4.0 / 9, 4};
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(cv["test_mse"][k].get<double>(), want[k], 1e-12) << "fold " << k;
  EXPECT_NEAR(cv["mean_test_mse"].get<double>(), (8 + 8.0 / 9) / 4, 1e-12);
  RunResult tooMany = run(binary() + " distill --data " + (dir / "data.csv").string() +
                          " --inputs x --targets u --test-fraction 0 --folds 5");
  EXPECT_EQ(tooMany.status, 2) << tooMany.out;
}

} // namespace

namespace {

// DAgger: the teacher is a saturating PD, u = clamp(-10 s - 2 w, -2, 2) (a linear policy file
// written here), and its own data has w = 2 s on every row, so s and w cannot be told apart
// and the first student keeps one term. Driving the plant, the student visits states with
// w != 2 s; relabelled by the teacher, they pin both gains.
TEST(SindyDagger, StudentDrivenStatesSeparateCollinearFeatures) {
  fs::path dir = scratchDir("distill-dagger");
  fs::create_directories(dir / "teacher");
  std::ofstream(dir / "teacher" / "policy.json")
      << R"({"format": "shiftlaw-policy", "version": 1, "algo": "td3", "env": "pendulum",
 "head": "gaussian", "obs_size": 3, "act_size": 1, "action_scale": [2.0],
 "actor": {"inputs": 3, "hidden": [], "outputs": 1, "activation": "tanh",
           "params": [0, -10, -2, 0]},
 "normalizer": {"observations": false, "mean": [0, 0, 0], "var": [1, 1, 1], "count": 1,
                "clip": 10, "epsilon": 1e-8}})";
  {
    std::ofstream csv(dir / "data.csv");
    csv << "episode,step,cos_th,sin_th,thdot,norm_cos_th,norm_sin_th,norm_thdot,torque\n";
    for (int e = 0; e < 5; ++e)
      for (int k = 0; k < 40; ++k) {
        double th = 2.5 * std::sin(0.3 * k + e), s = std::sin(th), c = std::cos(th), w = 2 * s;
        double u = std::clamp(-10 * s - 2 * w, -2.0, 2.0);
        csv << e << "," << k << fmt::format(",{},{},{},{},{},{},{}\n", c, s, w, c, s, w, u);
      }
  }
  nlohmann::json j = distillJson(
      dir, "--inputs cos_th,sin_th,thdot --targets torque --env pendulum --library "
           "terms:\"sin_th,thdot\" --threshold 0.01 --saturation-aware --saturation-margin 0 "
           "--dagger 2 --dagger-episodes 5 --teacher " +
               (dir / "teacher").string());
  const auto& rounds = j["dagger"]["rounds"];
  ASSERT_EQ(rounds.size(), 3u);
  EXPECT_EQ(rounds[0]["terms"], 1); // thdot = 2 sin_th on the teacher's rows
  EXPECT_EQ(rounds[1]["samples"].get<long>(), 200 + 5 * 200); // 5 episodes of 200 steps
  EXPECT_EQ(rounds[2]["terms"], 2);
  EXPECT_NEAR(rounds[2]["coefficients"][0][0].get<double>(), -10, 1e-6);
  EXPECT_NEAR(rounds[2]["coefficients"][0][1].get<double>(), -2, 1e-6);
  // The kept round is the best one while driving, and its law is the one written.
  size_t kept = j["dagger"]["kept_round"];
  for (const auto& r : rounds)
    EXPECT_LE(r["student_return"].get<double>(), rounds[kept]["student_return"].get<double>());
  EXPECT_EQ(j["coefficients"], rounds[kept]["coefficients"]);
}

} // namespace
