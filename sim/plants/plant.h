// The plant interface every environment implements, shared by eval, cosim and the trainer.
//
// A plant is a plain struct (no virtual functions, no heap allocation in reset or step) that
// says everything the layers above need to know about it where it is defined:
//   static constexpr const char* kName;  // the --env name
//   static constexpr int kObs, kAct;
//   static constexpr std::array<Signal, kObs> kObservations;  // names, units, ranges
//   static constexpr std::array<Signal, kAct> kActions;
//   void reset(uint64_t seed);           // Gymnasium reset(seed=seed)
//   void observe(float* obs) const;      // the observation, float32 as Gymnasium returns it
//   StepResult step(const double* action);
//   double actionHalfRange(int i) const; // a policy's output in [-1, 1] times this
// and optionally:
//   static constexpr int kChoices;       // discrete actions: StepResult stepDiscrete(int)
//   double shapedReward(const StepResult&) const;  // the trainer's default reward shaping
//   static constexpr bool kTerminatesAtGoal;       // termination is success (a "success" metric)
// and, for the closed-loop analysis (sim/analysis: linearisation, eigenvalues, margins):
//   static constexpr std::array<Signal, N> kStateSignals;  // the state the dynamics act on
//   void getState(double* x) const; void setState(const double* x);
//   void advance(const double* action);  // step()'s dynamics in double: no float32 rounding
//   void observeExact(double* obs) const;  // observe() in double
//   std::optional<OperatingPoint> operatingPoint() const;  // where the loop holds the plant
//   std::vector<int> neutralStates() const;  // states no observation sees (drift, not instability)
//   int commandDelay() const;                // control steps a command waits before it acts
// and, for hold quality (sim/hold.h):
//   HoldSpec holdSpec() const;               // the state that must hold still, and how still
// Batches are arrays of plants; the runners are templates, so the hot loop is direct calls.
// A new plant is its file here and one entry in registry.h's Plants list.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace shiftlaw::sim {

/// One observation or action component: its name (as rollout CSVs, laws and plots call it;
/// a Verilog keyword cannot be one), its unit ("-" for none), and the range it keeps when
/// the plant guarantees one (a student's port range; lo == hi: none, use the data's).
struct Signal {
  const char* name;
  const char* unit;
  double lo = 0, hi = 0;
  constexpr bool bounded() const { return lo < hi; }
};

/// Where a controller holds a plant: the state and the action that keep it there (an
/// equilibrium of the plant's step), which the closed-loop analysis linearises about.
struct OperatingPoint {
  const char* name;           ///< "upright", "hover"
  std::vector<double> state;  ///< one value per kStateSignals
  std::vector<double> action; ///< kAct values
};

/// What holding still means for a plant.
struct HoldSpec {
  int state = 0;         ///< the hold signal: an index into kStateSignals
  double peakToPeak = 0; ///< its largest peak to peak over the window that still holds
  /// Per action, the largest mean |u_k - u_(k-1)| that still holds; 0: not judged (a plant
  /// whose observation is noisy moves its command every step by design).
  std::vector<double> actionStep;
};

struct StepResult {
  double reward = 0;
  bool terminated = false; ///< the episode ended on its own (goal, failure)
  bool truncated = false;  ///< the time limit
};

/// Gymnasium's angle_normalize: ((x + pi) mod 2 pi) - pi with a floor modulo, in [-pi, pi).
double angleNormalize(double x);

} // namespace shiftlaw::sim
