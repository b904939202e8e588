#include "trainer/rl/env.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace shiftlaw::rl {

namespace {

template <typename Plant> class PlantEnv final : public Env {
public:
  PlantEnv(Plant p, EnvOptions o) : plant_(std::move(p)), options_(std::move(o)) {}

  int obsSize() const override { return Plant::kObs; }
  int actSize() const override {
    if constexpr (sim::kDiscrete<Plant>)
      return Plant::kChoices;
    else
      return Plant::kAct;
  }
  bool discrete() const override { return sim::kDiscrete<Plant>; }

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

} // namespace

void toPlantAction(sim::EnvId id, const float* u, double* action) {
  if (sim::discreteActions(id)) { // the index of a two-way choice, as the plant's sign
    action[0] = u[0] > 0.5f ? 1 : -1;
    return;
  }
  int n = sim::withPlant(id, [](auto p) { return decltype(p)::kAct; });
  for (int i = 0; i < n; ++i)
    action[i] = std::clamp(static_cast<double>(u[i]), -1.0, 1.0) * actionHalfRange(id, i);
}

std::unique_ptr<Env> makeEnv(sim::EnvId id, const EnvOptions& options) {
  return sim::withPlant(id, options.plant, [&](auto prototype) -> std::unique_ptr<Env> {
    using Plant = decltype(prototype);
    return std::make_unique<PlantEnv<Plant>>(prototype, options);
  });
}

} // namespace shiftlaw::rl
