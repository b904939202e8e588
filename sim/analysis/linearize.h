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

/// The controller's kAct outputs (zero past its own) on the plant's observation, in double, of
/// state x.
template <typename Plant, typename Controller>
void controllerAt(const Plant& prototype, const std::vector<double>& x, Controller&& controller,
                  double* out) {
  Plant p = prototype;
  p.setState(x.data());
  std::array<double, Plant::kObs> obs{};
  p.observeExact(obs.data());
  std::array<double, Plant::kAct> action{};
  controller(static_cast<const double*>(obs.data()), action.data());
  std::copy(action.begin(), action.end(), out);
}

/// A FloatLaw as a controller of controllerAt.
inline auto lawController(const FloatLaw& law) {
  return [&law](const double* obs, double* action) { law.evaluate(obs, action); };
}

/// d controller(observe(x)) / d x at op, on every plant state (linearize's L before the
/// neutral states are set apart).
template <typename Plant, typename Controller>
Eigen::MatrixXd fullGain(const Plant& prototype, const OperatingPoint& op,
                         Controller&& controller) {
  return jacobian(op.state, Plant::kAct, [&](const std::vector<double>& x, double* out) {
    controllerAt(prototype, x, controller, out);
  });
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

/// A controller: any callable `void(const double* obs, double* action)` (a law, a teacher's
/// network), the action vector zeroed before the call.
template <typename C>
concept ObservationController = requires(C c, const double* obs, double* action) {
  c(obs, action);
};

/// The plant's step about `op` (A, B) and the controller's gain through the observation (L), on
/// its states without the neutral ones, with the plant's command delay and control period.
template <Linearizable Plant, ObservationController Controller>
LinearLoop linearize(const Plant& prototype, const OperatingPoint& op, Controller&& controller) {
  constexpr long n = static_cast<long>(Plant::kStateSignals.size());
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
  loop.L = detail::fullGain(prototype, op, controller);
  std::vector<int> neutral;
  if constexpr (requires { prototype.neutralStates(); }) neutral = prototype.neutralStates();
  if constexpr (requires { prototype.commandDelay(); }) loop.delay = prototype.commandDelay();
  loop.controlDt = controlPeriod(prototype);
  return detail::withoutNeutral(std::move(loop), Plant::kStateSignals, neutral);
}

template <Linearizable Plant>
LinearLoop linearize(const Plant& prototype, const OperatingPoint& op, const FloatLaw& law) {
  return linearize(prototype, op, detail::lawController(law));
}

/// linearize's L alone, the same numbers: the one part of the loop that differs between two
/// laws on one plant (sim/analysis/population_stability.h keeps A and B).
template <Linearizable Plant>
Eigen::MatrixXd linearGain(const Plant& prototype, const OperatingPoint& op, const FloatLaw& law) {
  Eigen::MatrixXd full = detail::fullGain(prototype, op, detail::lawController(law));
  std::vector<int> neutral;
  if constexpr (requires { prototype.neutralStates(); }) neutral = prototype.neutralStates();
  std::vector<long> kept;
  for (long j = 0; j < full.cols(); ++j)
    if (std::find(neutral.begin(), neutral.end(), j) == neutral.end()) kept.push_back(j);
  Eigen::MatrixXd L(full.rows(), static_cast<long>(kept.size()));
  for (size_t c = 0; c < kept.size(); ++c)
    L.col(static_cast<long>(c)) = full.col(kept[c]);
  return L;
}

/// loopEquilibrium's budget: control steps of the loop run from the point, Newton steps after,
/// and how far (in each state's own unit, from the plant's point) the loop may wander before it
/// is said to rest nowhere near it.
inline constexpr int kRestSteps = 20000, kEquilibriumIterations = 50;
inline constexpr double kEquilibriumReach = 1.0;

/// Where the closed loop comes to rest when started at the plant's operating point: the loop
/// x -> step(x, controller(observe(x))) is run from op.state (in double, without delay) until
/// it stops moving, and that fixed point is polished by Newton's method, over the states that
/// are not neutral (those stay at op's value); the action is the controller's output there. A
/// law that commands op.action at op rests at op itself; a teacher with an offset rests where
/// gravity and its output balance (the pendulum's network at a few degrees). Running the loop
/// first, rather than Newton from op, finds the equilibrium the loop settles to, not an
/// unstable one elsewhere. nullopt when the loop leaves kEquilibriumReach of op, or is still
/// moving after kRestSteps (a limit cycle, a slow drift).
template <Linearizable Plant, ObservationController Controller>
std::optional<OperatingPoint> loopEquilibrium(const Plant& prototype, const OperatingPoint& op,
                                              Controller&& controller) {
  constexpr long n = static_cast<long>(Plant::kStateSignals.size());
  std::vector<int> neutral;
  if constexpr (requires { prototype.neutralStates(); }) neutral = prototype.neutralStates();
  std::vector<long> free;
  for (long j = 0; j < n; ++j)
    if (std::find(neutral.begin(), neutral.end(), j) == neutral.end()) free.push_back(j);
  auto full = [&](const std::vector<double>& z) {
    std::vector<double> x = op.state;
    for (size_t k = 0; k < free.size(); ++k)
      x[static_cast<size_t>(free[k])] = z[k];
    return x;
  };
  // One step of the loop from the free states z (next), and its residual next - z.
  auto loopStep = [&](const std::vector<double>& z, std::vector<double>& next) {
    std::vector<double> x = full(z);
    std::array<double, Plant::kAct> u{};
    detail::controllerAt(prototype, x, controller, u.data());
    Plant p = prototype;
    p.setState(x.data());
    p.advance(u.data());
    std::array<double, static_cast<size_t>(n)> after{};
    p.getState(after.data());
    next.resize(free.size());
    for (size_t k = 0; k < free.size(); ++k)
      next[k] = after[static_cast<size_t>(free[k])];
  };
  auto residual = [&](const std::vector<double>& z, double* out) {
    std::vector<double> next;
    loopStep(z, next);
    for (size_t k = 0; k < z.size(); ++k)
      out[k] = next[k] - z[k];
  };
  auto nearPoint = [&](const std::vector<double>& z) {
    for (size_t k = 0; k < z.size(); ++k)
      if (!(std::abs(z[k] - op.state[static_cast<size_t>(free[k])]) <= kEquilibriumReach))
        return false;
    return true;
  };
  std::vector<double> z, next;
  for (long j : free)
    z.push_back(op.state[static_cast<size_t>(j)]);
  const long m = static_cast<long>(free.size());
  bool settled = false;
  for (int k = 0; k < kRestSteps && !settled; ++k) {
    loopStep(z, next);
    double moved = 0;
    for (long i = 0; i < m; ++i)
      moved = std::max(moved, std::abs(next[static_cast<size_t>(i)] - z[static_cast<size_t>(i)]) /
                                  std::max(1.0, std::abs(next[static_cast<size_t>(i)])));
    z.swap(next);
    if (!nearPoint(z)) return std::nullopt;
    settled = moved < 1e-8;
  }
  if (!settled) return std::nullopt;
  // Newton polishes the settled state to the equilibrium itself (the run stops 1e-10 short).
  // Damped: a step is halved until the residual shrinks, so a network's kink (a ReLU's corner)
  // cannot throw it far; where no step shrinks it, the state is as exact as differences get.
  Eigen::VectorXd g(m), trial(m);
  residual(z, g.data());
  for (int it = 0; it < kEquilibriumIterations && g.norm() > 0; ++it) {
    Eigen::VectorXd dz = detail::jacobian(z, m, residual).fullPivLu().solve(-g);
    if (!dz.allFinite()) break;
    std::vector<double> step = z;
    bool shrank = false;
    for (double scale = 1; scale > 1e-6 && !shrank; scale /= 2) {
      for (long k = 0; k < m; ++k)
        step[static_cast<size_t>(k)] = z[static_cast<size_t>(k)] + scale * dz(k);
      residual(step, trial.data());
      shrank = trial.norm() < g.norm();
    }
    if (!shrank || !nearPoint(step)) break;
    z = std::move(step);
    g = trial;
  }
  OperatingPoint at{op.name, full(z), std::vector<double>(Plant::kAct)};
  detail::controllerAt(prototype, at.state, controller, at.action.data());
  return at;
}

/// The controller's output at the operating point (what it commands where the plant should rest).
template <Linearizable Plant, ObservationController Controller>
std::vector<double> outputAtOperatingPoint(const Plant& prototype, const OperatingPoint& op,
                                           Controller&& controller) {
  std::vector<double> action(Plant::kAct);
  detail::controllerAt(prototype, op.state, controller, action.data());
  return action;
}

template <Linearizable Plant>
std::vector<double> lawAtOperatingPoint(const Plant& prototype, const OperatingPoint& op,
                                        const FloatLaw& law) {
  return outputAtOperatingPoint(prototype, op, detail::lawController(law));
}

/// The plant's observation at its operating point and its derivative by each state that is not
/// neutral (central differences in double): the inner factor of the chain rule for anything
/// evaluated on the observation, such as a student's library features (trainer/sindy).
struct ObservationMap {
  OperatingPoint point;
  std::vector<double> obs;         ///< kObs values at the point
  Eigen::MatrixXd dObs;            ///< kObs x states: d observation / d state
  std::vector<std::string> states; ///< dObs's columns (LinearLoop::states' order)
};

template <Linearizable Plant>
ObservationMap observationMap(const Plant& prototype, const OperatingPoint& op) {
  constexpr long n = static_cast<long>(Plant::kStateSignals.size());
  std::vector<int> neutral;
  if constexpr (requires { prototype.neutralStates(); }) neutral = prototype.neutralStates();
  auto observe = [&](const std::vector<double>& x, double* out) {
    Plant p = prototype;
    p.setState(x.data());
    p.observeExact(out);
  };
  ObservationMap m;
  m.point = op;
  m.obs.resize(Plant::kObs);
  observe(op.state, m.obs.data());
  Eigen::MatrixXd full = detail::jacobian(op.state, Plant::kObs, observe);
  std::vector<long> kept;
  for (long j = 0; j < n; ++j)
    if (std::find(neutral.begin(), neutral.end(), j) == neutral.end()) {
      kept.push_back(j);
      m.states.push_back(Plant::kStateSignals[static_cast<size_t>(j)].name);
    }
  m.dObs.resize(Plant::kObs, static_cast<long>(kept.size()));
  for (size_t k = 0; k < kept.size(); ++k)
    m.dObs.col(static_cast<long>(k)) = full.col(kept[k]);
  return m;
}

} // namespace shiftlaw::sim
