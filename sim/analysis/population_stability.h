// Linear stability over a population of plants (issue 31): one linearisation per perturbed
// vehicle, not one of the nominal plant. The DelFly student that ties the flight PD on task B
// with --perturb 0.3 --delay 1 loses exactly the vehicles whose own linearised loop at hover is
// unstable (seeds 338, 353 and 724 of 0..999: spectral radius 1.0004-1.0048), and at --delay 2
// it has 13 such vehicles to the PD's 5, which is 98.4 % against 99.2 %. The nominal analysis
// sees none of it (radius 0.9927 for both). A few dozen simulated training episodes hold about
// one such vehicle; a linearisation costs about 45 us, a simulated episode about 1 ms, so the
// score can look at hundreds of vehicles for the price of a few episodes.
#pragma once

#include "sim/controllers.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"

#include "sim/analysis/closed_loop.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace shiftlaw::sim {

/// The vehicles a law must hold: each seed's reset() of `setup` draws one (a perturbed DelFly
/// and its command delay), linearised at that vehicle's own operating point.
struct StabilityPopulation {
  PlantSetup setup;
  std::vector<uint64_t> seeds;
  /// What the score takes off per vehicle the law's linear loop does not hold (the DelFly's: a
  /// fall's 100); 0: the population is not scored.
  double cost = 0;
  bool enabled() const { return cost > 0 && !seeds.empty(); }
};

/// Half the width of the ramp by which a vehicle counts as unstable: 0 at spectral radius
/// 1 - w, 1 at 1 + w. A derivative-free search then sees a vehicle coming before it tips over,
/// instead of a step; 0.002 is about a sixth of the spread between a good law's vehicles.
inline constexpr double kPopulationRamp = 0.002;

struct PopulationStability {
  int vehicles = 0;
  int unstable = 0;        ///< vehicles whose loop has spectral radius >= 1 (sim::isStable)
  double softUnstable = 0; ///< the same count through the ramp (what the score uses)
  double worstRadius = 0;
  std::vector<double> radii; ///< each vehicle's spectral radius, in seed order
  double penalty(double cost) const { return vehicles ? cost * softUnstable / vehicles : 0; }
};

/// A population linearised once. A vehicle's step (A, B) does not depend on the law, so a search
/// that judges thousands of laws on the same vehicles pays for it once; each law then costs its
/// own gain through the observation and one eigenvalue problem a vehicle.
class PopulationModel {
public:
  /// Each vehicle of `population` on env's plant (none where it has no linear analysis).
  PopulationModel(EnvId env, const StabilityPopulation& population);
  /// `law` on every vehicle, split over `threads`; the same figures with any number of them.
  PopulationStability judge(const FloatLaw& law, unsigned threads = 1) const;
  size_t vehicles() const { return loops_.size(); }

private:
  /// A vehicle's loop with `law`'s gain (the vehicle's A and B, computed once, inside).
  std::vector<std::function<LinearLoop(const FloatLaw&)>> loops_;
};

/// `law` on every vehicle of `population`: PopulationModel(env, population).judge(law).
PopulationStability populationStability(EnvId env, const StabilityPopulation& population,
                                        const FloatLaw& law);

} // namespace shiftlaw::sim
