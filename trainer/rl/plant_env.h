// Any plant type as the trainer's Env (env.h): the registry's plants go through it by EnvId,
// and a plant defined elsewhere (a test's, a user's) by its prototype, with no registry entry.
#pragma once

#include "trainer/rl/env.h"

#include <algorithm>
#include <array>

namespace shiftlaw::rl {

template <typename Plant> class PlantEnv final : public Env {
public:
  PlantEnv(Plant p, EnvOptions o) : plant_(std::move(p)), options_(std::move(o)) {}

  const char* name() const override { return Plant::kName; }
  int obsSize() const override { return Plant::kObs; }
  int actSize() const override {
    if constexpr (sim::kDiscrete<Plant>)
      return Plant::kChoices;
    else
      return Plant::kAct;
  }
  bool discrete() const override { return sim::kDiscrete<Plant>; }
  double actionHalfRange(int i) const override { return plant_.actionHalfRange(i); }

  void reset(uint64_t seed, float* obs) override {
    plant_.reset(seed);
    plant_.observe(obs);
    std::copy(obs, obs + Plant::kObs, lastObs_.begin());
  }

  EnvStep step(const float* action, float* obs) override {
    sim::StepResult r;
    if constexpr (sim::kDiscrete<Plant>) {
      r = plant_.stepDiscrete(static_cast<int>(action[0]));
    } else {
      std::array<double, Plant::kAct> a{};
      if (!options_.prior.empty()) {
        options_.prior.plantAction(lastObs_.data(), action, a.data());
      } else {
        for (int i = 0; i < Plant::kAct; ++i) {
          double u = std::clamp(static_cast<double>(action[i]), -1.0, 1.0);
          a[static_cast<size_t>(i)] = lo(i) + (u + 1) * 0.5 * (hi(i) - lo(i));
        }
      }
      r = plant_.step(a.data());
    }
    plant_.observe(obs);
    std::copy(obs, obs + Plant::kObs, lastObs_.begin());
    EnvStep s{r.reward, r.reward, r.terminated, r.truncated};
    if constexpr (sim::kShaped<Plant>) {
      if (options_.shapeReward) s.reward = plant_.shapedReward(r);
    }
    return s;
  }

  std::unique_ptr<Env> clone() const override { return std::make_unique<PlantEnv>(*this); }

private:
  double lo(int i) const { return -plant_.actionHalfRange(i); }
  double hi(int i) const { return plant_.actionHalfRange(i); }

  Plant plant_;
  EnvOptions options_;
  std::array<float, Plant::kObs> lastObs_{}; ///< what the policy acted on (the prior's input)
};

/// Trains on copies of `prototype` (reset by seed before every episode); the policy records no
/// registry plant.
template <typename Plant>
EnvSource envSource(const Plant& prototype, const EnvOptions& options = {}) {
  return {[prototype, options] { return std::make_unique<PlantEnv<Plant>>(prototype, options); },
          std::nullopt};
}

} // namespace shiftlaw::rl
