// Named hyperparameter sets (docs/training.md):
//   zoo    rl-baselines3-zoo's tuned settings (reference/rl.md), SB3's network sizes;
//   thesis the seed thesis's Table 1 grid (200k steps, [64, 64] ReLU, VecNormalize);
//   fast   this project's own tuning: the shortest time to a good teacher on 2 cores.
#pragma once

#include "trainer/rl/config.h"

namespace shiftlaw::rl {

/// The grid points of `preset` for one algorithm on one plant (one point unless the preset is
/// a grid). Throws UserError for an unknown preset or an algorithm the plant cannot use.
std::vector<RunConfig> presetGrid(const std::string& preset, sim::EnvId env,
                                  const std::string& algo);

/// The algorithms `--algo all` means for a plant (PPO alone on discrete actions).
std::vector<std::string> allAlgorithms(sim::EnvId env);

} // namespace shiftlaw::rl
