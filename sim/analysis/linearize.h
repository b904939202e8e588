// A plant and a law linearised about the plant's operating point (sim/plants/plant.h lists
// what a plant declares for it): central differences of the plant's step in double
// (advance()) and of the law evaluated on the plant's observation in double (observeExact),
// so no float32 rounding enters a derivative. Differentiating the law through the
// observation, rather than on the observation, keeps the law's input clamps out of it where
// the operating point sits on a range's edge (the pendulum's cos th = 1 upright).
#pragma once

#include "sim/analysis/closed_loop.h"
#include "sim/controllers.h"
#include "sim/plants/plant.h"
#include "sim/plants/registry.h"
#include "support/diagnostics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

template <typename Plant>
concept Linearizable = requires(Plant p, const Plant cp, double* x, const double* cx) {
  Plant::kStateSignals;
  cp.getState(x);
  p.setState(cx);
  p.advance(cx);
  cp.observeExact(x);
  { cp.operatingPoint() } -> std::same_as<std::optional<OperatingPoint>>;
};

/// The relative step of the central differences: about the cube root of double's epsilon,
/// where truncation and rounding errors balance (both near 1e-11 relative).
inline constexpr double kDifferenceStep = 1e-5;

namespace detail {

/// Column j of d f(x) / d x_j by central differences, f writing `rows` values.
template <typename F> Eigen::MatrixXd jacobian(const std::vector<double>& x, long rows, F&& f) {
  Eigen::MatrixXd J(rows, static_cast<long>(x.size()));
  std::vector<double> plus(static_cast<size_t>(rows)), minus(static_cast<size_t>(rows));
  for (size_t j = 0; j < x.size(); ++j) {
    double h = kDifferenceStep * std::max(1.0, std::abs(x[j]));
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    f(xp, plus.data());
    f(xm, minus.data());
    for (long i = 0; i < rows; ++i)
      J(i, static_cast<long>(j)) =
          (plus[static_cast<size_t>(i)] - minus[static_cast<size_t>(i)]) / (xp[j] - xm[j]);
  }
  return J;
}

/// The law's kAct outputs (zero past its own) on the plant's observation, in double, of state x.
template <typename Plant>
void lawAt(const Plant& prototype, const std::vector<double>& x, const FloatLaw& law, double* out) {
  Plant p = prototype;
  p.setState(x.data());
  std::array<double, Plant::kObs> obs{};
  p.observeExact(obs.data());
  std::array<double, Plant::kAct> action{};
  law.evaluate(obs.data(), action.data());
  std::copy(action.begin(), action.end(), out);
}

/// `loop` on the states not in `neutral`: a neutral state must be one nothing else reads (its
/// column in A a unit vector, in L zero), so dropping it leaves the other modes as they are.
template <size_t N>
LinearLoop withoutNeutral(LinearLoop loop, const std::array<Signal, N>& signals,
                          const std::vector<int>& neutral) {
  std::vector<long> kept;
  for (long j = 0; j < static_cast<long>(N); ++j) {
    bool isNeutral = std::find(neutral.begin(), neutral.end(), j) != neutral.end();
    if (isNeutral) {
      Eigen::VectorXd column = loop.A.col(j);
      column(j) -= 1;
      SHIFTLAW_ASSERT(column.cwiseAbs().maxCoeff() < 1e-9 &&
                          loop.L.col(j).cwiseAbs().maxCoeff() < 1e-9,
                      std::string("a neutral state that the loop reads: ") +
                          signals[static_cast<size_t>(j)].name);
      loop.neutral.push_back(signals[static_cast<size_t>(j)].name);
    } else {
      kept.push_back(j);
      loop.states.push_back(signals[static_cast<size_t>(j)].name);
      loop.units.push_back(signals[static_cast<size_t>(j)].unit);
    }
  }
  const long k = static_cast<long>(kept.size());
  Eigen::MatrixXd A(k, k), B(k, loop.B.cols()), L(loop.L.rows(), k);
  for (long r = 0; r < k; ++r) {
    B.row(r) = loop.B.row(kept[static_cast<size_t>(r)]);
    L.col(r) = loop.L.col(kept[static_cast<size_t>(r)]);
    for (long c = 0; c < k; ++c)
      A(r, c) = loop.A(kept[static_cast<size_t>(r)], kept[static_cast<size_t>(c)]);
  }
  loop.A = std::move(A);
  loop.B = std::move(B);
  loop.L = std::move(L);
  return loop;
}

} // namespace detail

/// The plant's step about `op` (A, B) and the law's gain through the observation (L), on its
/// states without the neutral ones, with the plant's command delay and control period.
template <Linearizable Plant>
LinearLoop linearize(const Plant& prototype, const OperatingPoint& op, const FloatLaw& law) {
  constexpr long n = static_cast<long>(Plant::kStateSignals.size()), m = Plant::kAct;
  auto next = [&](const std::vector<double>& x, const std::vector<double>& u, double* out) {
    Plant p = prototype;
    p.setState(x.data());
    p.advance(u.data());
    p.getState(out);
  };
  LinearLoop loop;
  loop.A = detail::jacobian(
      op.state, n, [&](const std::vector<double>& x, double* out) { next(x, op.action, out); });
  loop.B = detail::jacobian(
      op.action, n, [&](const std::vector<double>& u, double* out) { next(op.state, u, out); });
  loop.L = detail::jacobian(op.state, m, [&](const std::vector<double>& x, double* out) {
    detail::lawAt(prototype, x, law, out);
  });
  std::vector<int> neutral;
  if constexpr (requires { prototype.neutralStates(); }) neutral = prototype.neutralStates();
  if constexpr (requires { prototype.commandDelay(); }) loop.delay = prototype.commandDelay();
  loop.controlDt = controlPeriod(prototype);
  return detail::withoutNeutral(std::move(loop), Plant::kStateSignals, neutral);
}

/// The law's output at the operating point (what it commands where the plant should rest).
template <Linearizable Plant>
std::vector<double> lawAtOperatingPoint(const Plant& prototype, const OperatingPoint& op,
                                        const FloatLaw& law) {
  std::vector<double> action(Plant::kAct);
  detail::lawAt(prototype, op.state, law, action.data());
  return action;
}

} // namespace shiftlaw::sim
