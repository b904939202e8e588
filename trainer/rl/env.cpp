#include "trainer/rl/env.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace shiftlaw::rl {

namespace {

/// The DelFly policy's flapping-frequency offset range (Hz) around hover.
constexpr double kDelFlyFreqOffset = 5;

} // namespace

double delflyShapedReward(const sim::DelFly& p) {
  using D = sim::DelFly;
  double eTheta = p.s[D::Theta] - p.thetaRef, eZ = p.s[D::Z] - p.zRef;
  double df = p.fCmd - p.params.hoverFrequency();
  double cost =
      std::abs(eTheta) / 0.2 + std::abs(p.s[D::Q]) / 5 + std::abs(eZ) / 0.3 +
      (std::abs(p.s[D::U]) + std::abs(p.s[D::W])) / 2 +
      0.1 * (std::abs(p.gammaCmd) / p.params.maxDihedral + std::abs(df) / kDelFlyFreqOffset);
  return std::exp(-cost);
}

namespace {

template <typename Plant> class PlantEnv final : public Env {
public:
  PlantEnv(Plant p, EnvOptions o) : plant_(std::move(p)), options_(std::move(o)) {}

  int obsSize() const override { return Plant::kObs; }
  int actSize() const override {
    if constexpr (std::is_same_v<Plant, sim::CartPole>) return 2;
    return Plant::kAct;
  }
  bool discrete() const override { return std::is_same_v<Plant, sim::CartPole>; }

  void reset(uint64_t seed, float* obs) override {
    plant_.reset(seed);
    plant_.observe(obs);
    std::copy(obs, obs + Plant::kObs, lastObs_.begin());
  }

  EnvStep step(const float* action, float* obs) override {
    sim::StepResult r;
    if constexpr (std::is_same_v<Plant, sim::CartPole>) {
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
    if constexpr (std::is_same_v<Plant, sim::MountainCar>) {
      if (options_.shapeReward) {
        s.reward += 5 * std::abs(plant_.velocity) - 1;
        if (plant_.position >= 0.45) s.reward += 10;
      }
    }
    if constexpr (std::is_same_v<Plant, sim::DelFly>) {
      if (options_.shapeReward) s.reward = r.terminated ? 0.0 : delflyShapedReward(plant_);
    }
    return s;
  }

  std::unique_ptr<Env> clone() const override { return std::make_unique<PlantEnv>(*this); }

private:
  double lo(int i) const {
    if constexpr (std::is_same_v<Plant, sim::DelFly>) {
      return i == 0 ? -plant_.params.maxDihedral : -kDelFlyFreqOffset;
    } else {
      (void)i;
      return Plant::kActLo;
    }
  }
  double hi(int i) const { return -lo(i); }

  Plant plant_;
  EnvOptions options_;
  std::array<float, Plant::kObs> lastObs_{}; ///< what the policy acted on (the prior's input)
};

} // namespace

double actionHalfRange(sim::EnvId id, int i) {
  switch (id) {
  case sim::EnvId::Pendulum:
    return sim::Pendulum::kActHi;
  case sim::EnvId::MountainCar:
    return sim::MountainCar::kActHi;
  case sim::EnvId::CartPole:
    return 1;
  case sim::EnvId::DelFly:
    return i == 0 ? sim::DelFlyParams{}.maxDihedral : kDelFlyFreqOffset;
  }
  return 1;
}

void toPlantAction(sim::EnvId id, const float* u, double* action) {
  if (id == sim::EnvId::CartPole) {
    action[0] = u[0] > 0.5f ? 1 : -1;
    return;
  }
  int n = id == sim::EnvId::DelFly ? 2 : 1;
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
