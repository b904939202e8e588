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

/// One law's loop about the operating point.
struct LoopFigures {
  std::vector<double> output; ///< the law's output at the point, per plant action
  Eigen::MatrixXd gain;       ///< d output / d state there (LinearLoop::L)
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
};

/// The analysis of `law` on a plant; `outputErrorBound` is the design's proven bound per law
/// output (report.json's error_bound_per_output; empty: no rounding figures).
template <typename Plant>
LoopAnalysis analyzeLoop(const Plant& prototype, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound);
/// The same for a registry plant, set up as `setup` says.
LoopAnalysis analyzeLoop(EnvId env, const PlantSetup& setup, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound);

nlohmann::ordered_json loopAnalysisJson(const LoopAnalysis& a);
/// What `shiftlaw analyze` prints: the point, then a table of both laws' figures.
std::string loopAnalysisText(const LoopAnalysis& a);

namespace detail {
LoopFigures loopFigures(const LinearLoop& loop, std::vector<double> output,
                        const std::vector<double>& outputErrorBound);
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
    LinearLoop w = linearize(prototype, *op, written), i = linearize(prototype, *op, implemented);
    a.states = w.states, a.units = w.units, a.neutral = w.neutral;
    a.delay = w.delay, a.controlDt = w.controlDt;
    std::vector<double> bound = outputErrorBound;
    bound.resize(Plant::kAct, 0.0); // outputs the law does not have stay at zero
    a.written = detail::loopFigures(w, lawAtOperatingPoint(prototype, *op, written), {});
    a.implemented = detail::loopFigures(i, lawAtOperatingPoint(prototype, *op, implemented),
                                        outputErrorBound.empty() ? std::vector<double>{} : bound);
    return a;
  }
}

} // namespace shiftlaw::sim
