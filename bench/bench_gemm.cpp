// The matrix products of one gradient step, on their own: Eigen's GEMM (what the trainer uses)
// and, where CMake found it, OpenBLAS's sgemm on the same shapes, one thread each. The shapes
// are a layer's forward pass W (out x in) * H (in x batch), its weight gradient
// D (out x batch) * H^T, and the gradient it passes down W^T * D. GFLOP/s counts 2 per
// multiply-add (shown as GFLOP/s); compare with the peak bench_train prints.
//
//   build/bench/bench_gemm
#include <Eigen/Dense>
#include <benchmark/benchmark.h>

#ifdef SHIFTLAW_HAVE_OPENBLAS
#include <cblas.h>
#endif

namespace {

using Matrix = Eigen::MatrixXf;

enum Product { Forward, WeightGradient, PassDown };

struct Operands {
  Matrix w, h, d, out, dw, down;
  Operands(long rows, long depth, long batch)
      : w(Matrix::Random(rows, depth)), h(Matrix::Random(depth, batch)),
        d(Matrix::Random(rows, batch)), out(rows, batch), dw(Matrix::Zero(rows, depth)),
        down(depth, batch) {}
};

void report(benchmark::State& state, long rows, long depth, long batch) {
  state.counters["GFLOP"] = benchmark::Counter(2e-9 * static_cast<double>(rows * depth * batch),
                                                 benchmark::Counter::kIsIterationInvariantRate);
}

void eigenProduct(benchmark::State& state) {
  const long rows = state.range(0), depth = state.range(1), batch = state.range(2);
  const auto product = static_cast<Product>(state.range(3));
  Operands o(rows, depth, batch);
  for (auto _ : state) {
    switch (product) {
    case Forward:
      o.out.noalias() = o.w * o.h;
      break;
    case WeightGradient:
      o.dw.noalias() += o.d * o.h.transpose();
      break;
    case PassDown:
      o.down.noalias() = o.w.transpose() * o.d;
      break;
    }
    benchmark::ClobberMemory();
  }
  report(state, rows, depth, batch);
}

#ifdef SHIFTLAW_HAVE_OPENBLAS
void openblasProduct(benchmark::State& state) {
  openblas_set_num_threads(1);
  const int rows = static_cast<int>(state.range(0)), depth = static_cast<int>(state.range(1)),
            batch = static_cast<int>(state.range(2));
  const auto product = static_cast<Product>(state.range(3));
  Operands o(rows, depth, batch);
  for (auto _ : state) {
    switch (product) {
    case Forward:
      cblas_sgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, rows, batch, depth, 1, o.w.data(),
                  rows, o.h.data(), depth, 0, o.out.data(), rows);
      break;
    case WeightGradient:
      cblas_sgemm(CblasColMajor, CblasNoTrans, CblasTrans, rows, depth, batch, 1, o.d.data(), rows,
                  o.h.data(), depth, 1, o.dw.data(), rows);
      break;
    case PassDown:
      cblas_sgemm(CblasColMajor, CblasTrans, CblasNoTrans, depth, batch, rows, 1, o.w.data(), rows,
                  o.d.data(), rows, 0, o.down.data(), depth);
      break;
    }
    benchmark::ClobberMemory();
  }
  report(state, rows, depth, batch);
}
#endif

/// rows (fan_out), depth (fan_in), batch, product: the hidden layers of [64, 64], [256, 256]
/// and [400, 300] at batch 256.
void shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"out", "in", "batch", "product"});
  for (auto [rows, depth] : {std::pair{64, 64}, {256, 256}, {300, 400}})
    for (int product : {Forward, WeightGradient, PassDown})
      b->Args({rows, depth, 256, product});
}

} // namespace

BENCHMARK(eigenProduct)->Apply(shapes);
#ifdef SHIFTLAW_HAVE_OPENBLAS
BENCHMARK(openblasProduct)->Apply(shapes);
#endif
BENCHMARK_MAIN();
