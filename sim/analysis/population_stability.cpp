#include "sim/analysis/population_stability.h"

#include "sim/analysis/linearize.h"

#include <algorithm>
#include <thread>

namespace shiftlaw::sim {

namespace {

/// The vehicles of `seeds`, each with its step linearised at its own operating point. At the
/// vehicle's point itself, not where a law rests: a perturbed vehicle's rest is within
/// millimetres of it, and the radii agree to the fourth digit (measured on the DelFly student's
/// 1000 vehicles), at a fraction of loopEquilibrium's cost.
template <typename Plant>
std::vector<std::function<LinearLoop(const FloatLaw&)>>
vehicleLoops(Plant prototype, const std::vector<uint64_t>& seeds) {
  std::vector<std::function<LinearLoop(const FloatLaw&)>> loops;
  if constexpr (!kDiscrete<Plant> && Linearizable<Plant>) {
    for (uint64_t seed : seeds) {
      Plant vehicle = prototype;
      vehicle.reset(seed);
      std::optional<OperatingPoint> op = vehicle.operatingPoint();
      if (!op) return {};
      // The law's gain is the only part that differs between laws: linearise with none, keep
      // A and B, and fill in L per law.
      LinearLoop step = linearize(vehicle, *op, [](const double*, double*) {});
      loops.push_back([vehicle, point = *op, step](const FloatLaw& law) {
        LinearLoop loop = step;
        loop.L = linearGain(vehicle, point, law);
        return loop;
      });
    }
  }
  return loops;
}

} // namespace

PopulationModel::PopulationModel(EnvId env, const StabilityPopulation& population) {
  loops_ = withPlant(env, population.setup,
                     [&](auto prototype) { return vehicleLoops(prototype, population.seeds); });
}

PopulationStability PopulationModel::judge(const FloatLaw& law, unsigned threads) const {
  std::vector<double> radii(loops_.size());
  auto work = [&](size_t first, size_t stride) {
    for (size_t k = first; k < loops_.size(); k += stride) {
      LinearLoop loop = loops_[k](law);
      radii[k] = spectralRadius(closedLoopMatrix(loop, loop.delay));
    }
  };
  const size_t n = std::clamp<size_t>(threads, 1, std::max<size_t>(loops_.size(), 1));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < n; ++t)
    pool.emplace_back(work, t, n);
  work(0, n);
  for (std::thread& t : pool)
    t.join();
  PopulationStability s;
  for (double radius : radii) {
    ++s.vehicles;
    s.unstable += !isStable(radius);
    s.softUnstable +=
        std::clamp((radius - (1 - kPopulationRamp)) / (2 * kPopulationRamp), 0.0, 1.0);
    s.worstRadius = std::max(s.worstRadius, radius);
  }
  s.radii = std::move(radii);
  return s;
}

PopulationStability populationStability(EnvId env, const StabilityPopulation& population,
                                        const FloatLaw& law) {
  return PopulationModel(env, population).judge(law);
}

} // namespace shiftlaw::sim
