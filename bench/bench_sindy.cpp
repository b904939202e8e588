// SINDy fit times against PySINDy 1.7.5 on this machine (issue 6): 20,000 samples of
// (cos th, sin th, thdot) -> action with a degree-3 polynomial library (20 features);
// the thesis's Table 4 STLSQ grid (10 thresholds x 10 alphas, log-spaced, 100 fits; PySINDy:
// 7.4 s) and 50 ConstrainedSR3 fits (PySINDy: 2.7 s). Also the degree-5 library (56 features).
// The data: seeded pendulum states and a smooth saturating controller of them.
#include "trainer/rl/rng.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/optimizers.h"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace shiftlaw;

namespace {

struct Data {
  sindy::MatrixXd theta, y;
};

const Data& data(int degree) {
  static std::map<int, Data> cache;
  auto it = cache.find(degree);
  if (it != cache.end()) return it->second;
  rl::Rng rng(42);
  sindy::MatrixXd x(20000, 3), y(20000, 1);
  for (long i = 0; i < x.rows(); ++i) {
    double th = rng.uniform(-M_PI, M_PI), w = rng.uniform(-8, 8);
    x(i, 0) = std::cos(th), x(i, 1) = std::sin(th), x(i, 2) = w;
    y(i, 0) = 2 * std::tanh(-2 * std::sin(th) - 0.6 * w + 0.3 * w * std::cos(th));
  }
  sindy::Library lib = sindy::Library::polynomial({"c", "s", "w"}, degree);
  return cache[degree] = {lib.evaluate(x), y};
}

std::vector<double> logspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i)
    v.push_back(std::pow(10, std::log10(lo) + (std::log10(hi) - std::log10(lo)) * i / (n - 1)));
  return v;
}

/// The Table 4 grid, each fit by `fitOne`.
template <typename Fit> double table4Grid(Fit&& fitOne) {
  double sum = 0;
  for (double threshold : logspace(1e-5, 1e2, 10))
    for (double alpha : logspace(1e-5, 1e5, 10)) {
      sindy::FitOptions o;
      o.threshold = threshold;
      o.alpha = alpha;
      sum += fitOne(o).coef.sum();
    }
  return sum;
}

// Each fit from the raw data, as PySINDy does.
void stlsqGrid(benchmark::State& state) {
  const Data& d = data(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        table4Grid([&](const sindy::FitOptions& o) { return sindy::fit(d.theta, d.y, o); }));
  state.counters["fits"] = 100;
}
BENCHMARK(stlsqGrid)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

// The same grid as a search runs it: Theta = QR factored once for all 100 fits.
void stlsqGridShared(benchmark::State& state) {
  const Data& d = data(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sindy::Regression reg(d.theta, d.y);
    benchmark::DoNotOptimize(table4Grid([&](const sindy::FitOptions& o) { return reg.fit(o); }));
  }
  state.counters["fits"] = 100;
}
BENCHMARK(stlsqGridShared)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

void constrainedSr3(benchmark::State& state) {
  const Data& d = data(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    double sum = 0;
    for (double threshold : logspace(1e-3, 1e1, 50)) {
      sindy::FitOptions o;
      o.optimizer = "csr3";
      o.threshold = threshold;
      o.constraintLhs = sindy::MatrixXd::Zero(1, d.theta.cols());
      o.constraintLhs(0, 0) = 1; // pin the bias
      o.constraintRhs = sindy::VectorXd::Zero(1);
      sum += sindy::fit(d.theta, d.y, o).coef.sum(); // each fit from the raw data, as PySINDy
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["fits"] = 50;
}
BENCHMARK(constrainedSr3)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
