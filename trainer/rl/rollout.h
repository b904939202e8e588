// A teacher's deterministic episodes as the distiller's data (the rollout CSV, sim/rollout_csv.h):
// each control step's raw and normalised observation and the teacher's action. With a driver
// (DAgger), the driver's action moves the plant while the teacher's is recorded.
#pragma once

#include "sim/controllers.h"
#include "sim/plant_setup.h"
#include "trainer/rl/policy.h"

#include <cstdint>
#include <string>

namespace shiftlaw::rl {

struct RolloutOptions {
  long episodes = 100;
  uint64_t firstSeed = 100000; ///< away from the evaluation seeds 0..999
  sim::PlantSetup plant;
  sim::FloatLaw* driver = nullptr; ///< moves the plant when given (DAgger)
};

struct RolloutData {
  std::string csv;       ///< header and one line per control step
  double meanReturn = 0; ///< of the episodes as driven
};

/// Episodes firstSeed .. firstSeed + episodes - 1 of `policy` on its own plant.
RolloutData recordRollout(const Policy& policy, const RolloutOptions& options);

} // namespace shiftlaw::rl
