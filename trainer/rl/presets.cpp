#include "trainer/rl/presets.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

namespace shiftlaw::rl {

namespace {

std::string num(double v) {
  return fmt::format("{:g}", v);
}

RunConfig zoo(sim::EnvId env, const std::string& algo) {
  RunConfig r;
  r.algo = algo;
  switch (env) {
  case sim::EnvId::Pendulum:
    if (algo == "ppo") {
      PpoConfig& c = r.ppo;
      c.nEnvs = 4, c.nSteps = 1024, c.gaeLambda = 0.95, c.gamma = 0.9, c.nEpochs = 10;
      c.entCoef = 0, c.learningRate = 1e-3, c.clipRange = 0.2;
      c.useSde = true, c.sdeSampleFreq = 4;
      r.steps = 100000;
    } else if (algo == "sac") {
      r.sac.learningRate = 1e-3;
      r.steps = 20000;
    } else {
      Td3Config& c = r.td3;
      c.gamma = 0.98, c.bufferSize = 200000, c.learningStarts = 10000, c.actionNoise = 0.1;
      c.learningRate = 1e-3, c.net = {400, 300};
      r.steps = 20000;
    }
    break;
  case sim::EnvId::MountainCar:
    // Sparse reward: the thesis's shaping (on by default for mountaincar) makes it learnable.
    if (algo == "ppo") {
      r.ppo.nEnvs = 4, r.ppo.nSteps = 1024, r.ppo.gamma = 0.99, r.ppo.learningRate = 1e-3;
      r.ppo.logStdInit = 0;
      r.steps = 100000;
    } else if (algo == "sac") {
      r.sac.learningRate = 3e-4, r.sac.bufferSize = 50000, r.sac.batchSize = 512;
      r.sac.gamma = 0.9999, r.sac.tau = 0.01, r.sac.learningStarts = 0, r.sac.initEntCoef = 0.1;
      r.sac.net = {64, 64};
      r.steps = 50000;
    } else {
      r.td3.learningRate = 1e-3, r.td3.actionNoise = 0.5, r.td3.learningStarts = 1000;
      r.td3.net = {64, 64};
      r.steps = 50000;
    }
    break;
  case sim::EnvId::CartPole: {
    PpoConfig& c = r.ppo;
    c.nEnvs = 8, c.nSteps = 32, c.batchSize = 256, c.gaeLambda = 0.8, c.gamma = 0.98;
    c.nEpochs = 20, c.entCoef = 0, c.learningRate = 1e-3, c.clipRange = 0.2;
    r.steps = 100000;
    break;
  }
  case sim::EnvId::DelFly:
    if (algo == "ppo") {
      r.ppo.nEnvs = 4, r.ppo.nSteps = 1024, r.ppo.gamma = 0.99, r.ppo.learningRate = 3e-4;
      r.steps = 200000;
    } else if (algo == "sac") {
      // 200k steps: where the residual teacher of docs/training.md ("The DelFly") stops gaining.
      r.sac.learningRate = 1e-3, r.sac.net = {64, 64};
      r.steps = 200000;
    } else {
      r.td3.learningRate = 1e-3, r.td3.net = {64, 64}, r.td3.learningStarts = 1000;
      r.steps = 50000;
    }
    r.normalize.observations = true;
    break;
  }
  return r;
}

/// Table 1: PPO lr x ent_coef (batch 256, n_steps 1024); SAC and TD3 lr x tau x batch (buffer
/// 500k). 200k steps, [64, 64] ReLU, VecNormalize.
std::vector<RunConfig> thesis(sim::EnvId env, const std::string& algo) {
  std::vector<RunConfig> grid;
  RunConfig base = zoo(env, algo);
  base.steps = 200000;
  base.normalize.observations = true;
  base.normalize.rewards = true;
  for (double lr : {1e-3, 1e-4, 1e-5}) {
    if (algo == "ppo") {
      for (double ent : {0.001, 0.01}) {
        RunConfig r = base;
        r.ppo.learningRate = lr, r.ppo.entCoef = ent, r.ppo.batchSize = 256, r.ppo.nSteps = 1024;
        r.ppo.net = {64, 64}, r.ppo.activation = Activation::ReLU;
        r.label = fmt::format("lr={},ent_coef={}", num(lr), num(ent));
        grid.push_back(r);
      }
      continue;
    }
    for (double tau : {0.005, 0.01})
      for (int batch : {256, 512}) {
        RunConfig r = base;
        if (algo == "sac") {
          r.sac.learningRate = lr, r.sac.tau = tau, r.sac.batchSize = batch;
          r.sac.bufferSize = 500000, r.sac.net = {64, 64};
        } else {
          r.td3.learningRate = lr, r.td3.tau = tau, r.td3.batchSize = batch;
          r.td3.bufferSize = 500000, r.td3.net = {64, 64};
        }
        r.label = fmt::format("lr={},tau={},batch={}", num(lr), num(tau), batch);
        grid.push_back(r);
      }
  }
  return grid;
}

/// Measured on this machine (docs/training.md): small networks, the zoo's learning rates.
RunConfig fast(sim::EnvId env, const std::string& algo) {
  RunConfig r = zoo(env, algo);
  if (env == sim::EnvId::Pendulum) {
    if (algo == "sac") {
      r.sac.net = {64, 64};
      r.steps = 12000;
    } else if (algo == "td3") {
      r.td3.net = {64, 64};
      r.td3.learningStarts = 2000;
      r.steps = 12000;
    } else {
      // Smaller minibatches, more epochs: >= -168 to -184 on all of seeds 0..5 (the zoo's
      // settings alone spread from -190 to -235).
      r.ppo.batchSize = 128, r.ppo.nEpochs = 20;
      r.steps = 100000;
    }
  }
  return r;
}

} // namespace

std::vector<std::string> allAlgorithms(sim::EnvId env) {
  if (env == sim::EnvId::CartPole) return {"ppo"};
  return {"ppo", "sac", "td3"};
}

std::vector<RunConfig> presetGrid(const std::string& preset, sim::EnvId env,
                                  const std::string& algo) {
  if (algo != "ppo" && algo != "sac" && algo != "td3")
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown --algo '{}' (ppo, sac, td3 or all)", algo));
  if (env == sim::EnvId::CartPole && algo != "ppo")
    userError(nullptr, {}, "E-usage",
              fmt::format("{} needs continuous actions; cartpole is discrete (use ppo)", algo));
  std::vector<RunConfig> grid;
  if (preset == "zoo")
    grid = {zoo(env, algo)};
  else if (preset == "fast")
    grid = {fast(env, algo)};
  else if (preset == "thesis")
    grid = thesis(env, algo);
  else
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown --preset '{}' (zoo, thesis or fast)", preset));
  for (auto& r : grid)
    if (r.label.empty()) r.label = preset;
  return grid;
}

} // namespace shiftlaw::rl
