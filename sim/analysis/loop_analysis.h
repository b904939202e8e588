// `shiftlaw analyze` as a library: a law (as written, and as the hardware implements it) in
// closed loop with a plant, linearised about the plant's operating point (linearize.h):
// the law's output there, the loop's eigenvalues and spectral radius, the gain and delay
// margins (closed_loop.h), and for the implemented law what its proven rounding bound, as an
// error on the output at every step, can do to each state.
#pragma once

#include "runtime/law_impl.h"
#include "sim/analysis/closed_loop.h"
#include "sim/analysis/linearize.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"

#include <nlohmann/json.hpp>

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// One law's loop about where it holds the plant: its equilibrium near the plant's operating
/// point (loopEquilibrium), or the point itself where there is none.
struct LoopFigures {
  std::vector<double> output; ///< the law's output at the plant's point, per plant action
  /// Where the loop rests (every plant state, and the action there); empty when Newton found
  /// no equilibrium near the point (the figures are then about the point itself).
  std::vector<double> rest, restAction;
  bool restsAtPoint = false; ///< rest is the plant's point (to 1e-9)
  Eigen::MatrixXd gain;      ///< d output / d state where it rests (LinearLoop::L)
  std::vector<std::complex<double>> eigenvalues;
  double spectralRadius = 0;
  Margins margins;
  /// Per state: the largest deviation the rounding bound can cause (empty: not asked for).
  std::vector<double> roundingBound;
  bool stable() const { return isStable(spectralRadius); }
};

struct LoopAnalysis {
  std::string plant;
  /// Why there is no linear analysis ("" when there is one): a plant without an operating
  /// point, or with discrete actions.
  std::string none;
  std::string point;                 ///< the operating point's name ("upright", "hover")
  std::vector<double> state, action; ///< the point: every plant state (kStateSignals), the action
  std::vector<std::string> pointStates;            ///< the names of `state`
  std::vector<std::string> states, units, neutral; ///< the analysed states, and those set apart
  std::vector<std::string> actions, actionUnits;
  int delay = 0;           ///< the plant's own command delay, control steps
  double controlDt = 0;    ///< s
  LoopFigures written;     ///< the law as written (L)
  LoopFigures implemented; ///< the coefficients the hardware holds (L_impl), with rounding
  /// The teacher the law was distilled from, when the caller gives one (controllerFigures).
  std::optional<LoopFigures> teacher;
};

/// The analysis of `law` on a plant; `outputErrorBound` is the design's proven bound per law
/// output (report.json's error_bound_per_output; empty: no rounding figures).
template <typename Plant>
LoopAnalysis analyzeLoop(const Plant& prototype, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound);
/// The same for a registry plant, set up as `setup` says.
LoopAnalysis analyzeLoop(EnvId env, const PlantSetup& setup, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound);

/// The figures of any controller (a teacher's network) about the plant's operating point, with
/// no rounding bound; nullopt where the plant has no linear analysis (LoopAnalysis::none).
template <typename Plant, ObservationController Controller>
std::optional<LoopFigures> controllerFigures(const Plant& prototype, Controller&& controller);

/// The observation map about a registry plant's operating point; nullopt where the plant has
/// no linear analysis.
std::optional<ObservationMap> observationMapAt(EnvId env, const PlantSetup& setup);

nlohmann::ordered_json loopAnalysisJson(const LoopAnalysis& a);
/// What `shiftlaw analyze` prints: the point, then a table of both laws' figures.
std::string loopAnalysisText(const LoopAnalysis& a);

namespace detail {
LoopFigures loopFigures(const LinearLoop& loop, std::vector<double> output,
                        const std::vector<double>& outputErrorBound);

/// loopFigures linearised where the controller holds the plant near `op`.
template <typename Plant, typename Controller>
LoopFigures figuresAbout(const Plant& prototype, const OperatingPoint& op, Controller&& controller,
                         const std::vector<double>& outputErrorBound) {
  std::optional<OperatingPoint> rest = loopEquilibrium(prototype, op, controller);
  LoopFigures f = loopFigures(linearize(prototype, rest ? *rest : op, controller),
                              outputAtOperatingPoint(prototype, op, controller), outputErrorBound);
  if (rest) {
    f.rest = rest->state, f.restAction = rest->action;
    double off = 0;
    for (size_t i = 0; i < op.state.size(); ++i)
      off = std::max(off, std::abs(rest->state[i] - op.state[i]));
    f.restsAtPoint = off < 1e-9;
  }
  return f;
}
} // namespace detail

template <typename Plant>
LoopAnalysis analyzeLoop(const Plant& prototype, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound) {
  LoopAnalysis a;
  a.plant = Plant::kName;
  for (const Signal& s : Plant::kActions)
    a.actions.push_back(s.name), a.actionUnits.push_back(s.unit);
  if constexpr (requires { prototype.operatingPoint(); }) {
    if (!prototype.operatingPoint()) {
      a.none = "it has no operating point: its task is to reach a goal, not to hold a state";
      return a;
    }
  }
  if constexpr (kDiscrete<Plant>) {
    a.none = "its actions are discrete (a push one way or the other): a relay has no "
             "linearisation";
    return a;
  } else if constexpr (!Linearizable<Plant>) {
    a.none = "it declares no state to linearise (sim/plants/plant.h)";
    return a;
  } else {
    std::optional<OperatingPoint> op = prototype.operatingPoint();
    a.point = op->name, a.state = op->state, a.action = op->action;
    for (const Signal& s : Plant::kStateSignals)
      a.pointStates.push_back(s.name);
    FloatLaw written = FloatLaw::fromLawImpl(law, false),
             implemented = FloatLaw::fromLawImpl(law, true);
    LinearLoop w = linearize(prototype, *op, written); // the states' names, delay and period
    a.states = w.states, a.units = w.units, a.neutral = w.neutral;
    a.delay = w.delay, a.controlDt = w.controlDt;
    std::vector<double> bound = outputErrorBound;
    bound.resize(Plant::kAct, 0.0); // outputs the law does not have stay at zero
    a.written = detail::figuresAbout(prototype, *op, detail::lawController(written), {});
    a.implemented = detail::figuresAbout(prototype, *op, detail::lawController(implemented),
                                         outputErrorBound.empty() ? std::vector<double>{} : bound);
    return a;
  }
}

template <typename Plant, ObservationController Controller>
std::optional<LoopFigures> controllerFigures(const Plant& prototype, Controller&& controller) {
  if constexpr (kDiscrete<Plant> || !Linearizable<Plant>) {
    return std::nullopt;
  } else {
    std::optional<OperatingPoint> op = prototype.operatingPoint();
    if (!op) return std::nullopt;
    return detail::figuresAbout(prototype, *op, controller, {});
  }
}

} // namespace shiftlaw::sim
