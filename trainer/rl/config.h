// Hyperparameters as plain structs whose defaults are Stable-Baselines3 2.x's, and the
// training interface every algorithm implements (one file each: ppo.cpp, sac.cpp, td3.cpp).
#pragma once

#include "trainer/rl/env.h"
#include "trainer/rl/normalizer.h"
#include "trainer/rl/policy.h"

#include <functional>
#include <string>
#include <vector>

namespace shiftlaw::rl {

struct PpoConfig {
  int nEnvs = 1, nSteps = 2048, batchSize = 64, nEpochs = 10;
  double learningRate = 3e-4, gamma = 0.99, gaeLambda = 0.95, clipRange = 0.2, entCoef = 0,
         vfCoef = 0.5, maxGradNorm = 0.5, logStdInit = 0;
  bool normalizeAdvantage = true;
  std::vector<int> net{64, 64};
  Activation activation = Activation::Tanh;
  /// Generalised state-dependent exploration (SB3 use_sde): noise = latent . W_eps, with the
  /// exploration matrix resampled every sdeSampleFreq steps (-1: once per rollout).
  bool useSde = false;
  int sdeSampleFreq = -1;
};

struct SacConfig {
  long bufferSize = 1'000'000, learningStarts = 100;
  int batchSize = 256, trainFreq = 1, gradientSteps = 1;
  double learningRate = 3e-4, tau = 0.005, gamma = 0.99, initEntCoef = 1;
  std::vector<int> net{256, 256};
};

struct Td3Config {
  long bufferSize = 1'000'000, learningStarts = 100;
  int batchSize = 256, trainFreq = 1, gradientSteps = 1, policyDelay = 2;
  double learningRate = 1e-3, tau = 0.005, gamma = 0.99, actionNoise = 0.1, targetPolicyNoise = 0.2,
         targetNoiseClip = 0.5;
  std::vector<int> net{400, 300};
};

/// One training run: an algorithm with its settings, a plant, a seed and a step budget.
struct RunConfig {
  std::string algo; ///< ppo | sac | td3
  PpoConfig ppo;
  SacConfig sac;
  Td3Config td3;
  NormalizerSettings normalize; ///< gamma is taken from the algorithm
  long steps = 20000;
  uint64_t seed = 0;
  /// Threads inside the run (1 or 2): SAC and TD3 run their twin critics, and each layer's two
  /// backward products, side by side. The results are the same bits for either.
  int threadsPerRun = 1;
  std::string label; ///< the grid point, for reports ("lr=1e-3,tau=0.005")
};

struct CurvePoint {
  long step;
  int episodes;
  double meanReturn; ///< the last 10 episodes' true return
  double meanShaped; ///< the same with the learner's (shaped) reward
  double seconds;
};

struct Progress {
  long step = 0, total = 0; ///< environment steps done, and those the run will take
  long warmup = 0;          ///< the first steps act at random (off-policy learning_starts)
  int episodes = 0;
  double recentReturn = 0, seconds = 0;
};
using ProgressFn = std::function<void(const Progress&)>;

/// The environment steps a run really takes: PPO finishes its last rollout, so it rounds
/// run.steps up to a multiple of n_steps x n_envs.
long plannedSteps(const RunConfig& run);

struct TrainResult {
  Policy policy;
  std::vector<CurvePoint> curve;
  double seconds = 0;
  long steps = 0;
  bool diverged = false;
  std::string divergence; ///< what went wrong (NaN in the loss, exploding values)
};

TrainResult trainPpo(const EnvSource& env, const RunConfig& run, const ProgressFn& progress = {});
TrainResult trainSac(const EnvSource& env, const RunConfig& run, const ProgressFn& progress = {});
TrainResult trainTd3(const EnvSource& env, const RunConfig& run, const ProgressFn& progress = {});
/// run.algo on any plant (envSource(prototype) for one outside the registry).
TrainResult train(const EnvSource& env, const RunConfig& run, const ProgressFn& progress = {});
/// run.algo on a registry plant; with envOptions.prior, a residual policy that keeps the prior.
TrainResult train(sim::EnvId env, const EnvOptions& envOptions, const RunConfig& run,
                  const ProgressFn& progress = {});

} // namespace shiftlaw::rl
