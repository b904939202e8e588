#include "trainer/rl/rollout.h"

#include "sim/episode.h"
#include "sim/rollout_csv.h"

#include <algorithm>

namespace shiftlaw::rl {

namespace {

/// Records each step's raw and normalised observation and the teacher's action; a driver, if
/// any, then replaces the action that moves the plant.
struct Recorder {
  const Policy& policy;
  const sim::RolloutCsv& layout;
  std::string& csv;
  int actions;
  sim::FloatLaw* driver;
  uint64_t episode = 0;
  int step = 0;

  void beginEpisode(uint64_t seed) { episode = seed, step = 0; }
  void act(const float* obs, double* action) {
    policy.plantAction(obs, action);
    sim::RolloutStep s;
    s.episode = static_cast<double>(episode);
    s.step = step++;
    s.observation.assign(obs, obs + policy.obsSize);
    s.normalized.resize(static_cast<size_t>(policy.obsSize));
    policy.normalizedObservation(obs, s.normalized.data());
    s.action.assign(action, action + actions);
    csv += layout.line(s);
    if (driver) {
      std::fill(action, action + actions, 0.0);
      driver->act(obs, action);
    }
  }
};

} // namespace

RolloutData recordRollout(const Policy& policy, const RolloutOptions& o) {
  sim::RolloutCsv layout(policy.registeredPlant());
  RolloutData data;
  data.csv = layout.header();
  Recorder rec{policy, layout, data.csv,
               static_cast<int>(sim::actionNames(policy.registeredPlant()).size()), o.driver};
  double total = 0;
  sim::withPlant(policy.registeredPlant(), o.plant, [&](auto plant) {
    for (long e = 0; e < o.episodes; ++e)
      total += sim::runEpisode(plant, rec, o.firstSeed + static_cast<uint64_t>(e)).ret;
    return 0;
  });
  data.meanReturn = o.episodes > 0 ? total / static_cast<double>(o.episodes) : 0;
  return data;
}

} // namespace shiftlaw::rl
