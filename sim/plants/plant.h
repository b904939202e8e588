// The plant interface every environment implements, shared by eval, cosim and the trainer.
//
// A plant is a plain struct (no virtual functions, no heap allocation in reset or step) with:
//   static constexpr const char* kName;  static constexpr int kObs, kAct;
//   static constexpr int kMaxSteps;      // the time limit (truncation)
//   void reset(uint64_t seed);           // Gymnasium reset(seed=seed)
//   void observe(float* obs) const;      // the observation, float32 as Gymnasium returns it
//   StepResult step(const double* action);
// Batches are arrays of plants; the runners are templates, so the hot loop is direct calls.
#pragma once

#include <cstdint>

namespace shiftlaw::sim {

struct StepResult {
  double reward = 0;
  bool terminated = false; ///< the episode ended on its own (goal, failure)
  bool truncated = false;  ///< the time limit
};

/// Gymnasium's angle_normalize: ((x + pi) mod 2 pi) - pi with a floor modulo, in [-pi, pi).
double angleNormalize(double x);

} // namespace shiftlaw::sim
