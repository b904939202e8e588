// The student search's and the closed-loop refinement's stability check (issue 31): a law
// whose loop, linearised where it holds the plant, decays too slowly or cannot take the delay
// it must fly with is not a controller, whatever return it scores on a few dozen seeds.
#pragma once

#include "sim/controllers.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"

#include <string>

namespace shiftlaw::sim {

/// A recipe's limits (0: that check is off).
struct StabilityLimit {
  /// The loop's spectral radius at the plant's own delay must not exceed this.
  double maxSpectralRadius = 0;
  /// The loop must stay stable with this many control steps of command delay (the plant's own
  /// included): its delay margin, at least.
  int minDelaySteps = 0;
  bool enabled() const { return maxSpectralRadius > 0 || minDelaySteps > 0; }
};

struct StabilityVerdict {
  bool pass = true;
  /// The loop's spectral radius at the plant's delay; 0 when the plant has no linear analysis
  /// (no operating point, discrete actions): the check then passes, having nothing to judge.
  double spectralRadius = 0;
  std::string reason; ///< why not, in the candidate table's words ("" when it passes)
  /// How far past the limits (0 when it passes): the refinement's penalty grows with it, so a
  /// derivative-free search is led back towards stable laws rather than dropped on a plateau.
  double excess = 0;
};

/// `law` on the plant `env` set up as `setup`, against `limit`.
StabilityVerdict checkStability(EnvId env, const PlantSetup& setup, const FloatLaw& law,
                                const StabilityLimit& limit);

} // namespace shiftlaw::sim
