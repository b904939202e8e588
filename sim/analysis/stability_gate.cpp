#include "sim/analysis/stability_gate.h"

#include "sim/analysis/loop_analysis.h"

#include <fmt/format.h>

namespace shiftlaw::sim {

namespace {

template <typename Plant>
StabilityVerdict check(const Plant& prototype, const FloatLaw& law, const StabilityLimit& limit) {
  StabilityVerdict v;
  if constexpr (kDiscrete<Plant> || !Linearizable<Plant>) {
    return v;
  } else {
    std::optional<OperatingPoint> op = prototype.operatingPoint();
    if (!op || !limit.enabled()) return v;
    auto controller = detail::lawController(law);
    std::optional<OperatingPoint> rest = loopEquilibrium(prototype, *op, controller);
    LinearLoop loop = linearize(prototype, rest ? *rest : *op, controller);
    v.spectralRadius = spectralRadius(closedLoopMatrix(loop, loop.delay));
    if (limit.maxSpectralRadius > 0 && v.spectralRadius > limit.maxSpectralRadius) {
      v.pass = false;
      v.excess += v.spectralRadius - limit.maxSpectralRadius;
      v.reason = fmt::format("spectral radius {:.4f} > {:g} at {}", v.spectralRadius,
                             limit.maxSpectralRadius, op->name);
    }
    if (limit.minDelaySteps > loop.delay) {
      double delayed = spectralRadius(closedLoopMatrix(loop, limit.minDelaySteps));
      if (!isStable(delayed)) {
        v.pass = false;
        v.excess += delayed - 1 + kMarginalTolerance;
        v.reason += fmt::format("{}not stable with a {}-step delay (spectral radius {:.4f})",
                                v.reason.empty() ? "" : "; ", limit.minDelaySteps, delayed);
      }
    }
    return v;
  }
}

} // namespace

StabilityVerdict checkStability(EnvId env, const PlantSetup& setup, const FloatLaw& law,
                                const StabilityLimit& limit) {
  return withPlant(env, setup, [&](auto prototype) { return check(prototype, law, limit); });
}

} // namespace shiftlaw::sim
