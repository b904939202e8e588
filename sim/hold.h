// Hold quality (issue 31): how still a controller keeps the plant once the task is done. A
// mean return barely sees a law that swings a degree and moves its torque every step for the
// rest of the episode; a control engineer sees nothing else. Measured over the last half of
// each episode that runs its full length, online (a few comparisons a step, one sample of the
// hold signal kept), so every episode runner has it at no real cost.
//
// A plant opts in with `HoldSpec holdSpec() const` (plant.h: the signal that must hold still
// and the tolerances); plants without one record no hold.
#pragma once

#include "sim/plants/registry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace shiftlaw::sim {

/// One episode's last half.
struct HoldRecord {
  bool complete = false;             ///< the episode ran its full length (else nothing held)
  std::vector<double> obsPeakToPeak; ///< per observation, as the controller saw them
  double peakToPeak = 0;             ///< the hold signal's, in its unit
  std::vector<double> actionStep;    ///< per action: mean |u_k - u_(k-1)| per control step
  /// The hold signal's oscillation frequency from its crossings of its own mean (Hz); 0 when it
  /// does not cross.
  double frequencyHz = 0;
  /// A sustained oscillation: over the last quarter of the episode the signal exceeds the
  /// tolerance, has not decayed to under half of the quarter before, completes two periods or
  /// more, and repeats itself (autocorrelation above 0.5 one period apart), so a decaying
  /// transient, a slow drift and sensor-noise jitter are not counted.
  bool limitCycle = false;
  bool holds = false; ///< complete, within the spec's peak to peak and every judged action step
};

template <typename Plant>
concept HasHoldSpec = requires(const Plant p) {
  { p.holdSpec() } -> std::same_as<HoldSpec>;
  p.getState(static_cast<double*>(nullptr));
};

/// The episode's length when it is not cut short.
template <typename Plant> int episodeLength(const Plant& p) {
  if constexpr (requires { p.maxSteps; })
    return p.maxSteps;
  else
    return Plant::kMaxSteps;
}

namespace detail {
/// limitCycle's test and the frequency, on the window's samples (detail: tests reach it).
void judgeOscillation(const std::vector<double>& window, double dt, double tolerance,
                      HoldRecord& r);
} // namespace detail

/// Watches the plant after every step of one episode; end() fills the record.
template <typename Plant> struct HoldTracker {
  static constexpr bool kEnabled = HasHoldSpec<Plant>;
  int step_ = 0, from_ = 0, signal_ = 0; ///< signal_: the spec's state, read once
  std::array<float, Plant::kObs> lo_{}, hi_{};
  std::array<double, Plant::kAct> last_{}, moved_{};
  std::vector<double> samples_;

  void begin(const Plant& p) {
    if constexpr (kEnabled) {
      from_ = episodeLength(p) / 2;
      signal_ = p.holdSpec().state; // not per step: a HoldSpec holds a vector
      lo_.fill(std::numeric_limits<float>::infinity());
      hi_.fill(-std::numeric_limits<float>::infinity());
      samples_.reserve(static_cast<size_t>(episodeLength(p) - from_));
    }
  }
  void step(const Plant& p, const double* action) {
    if constexpr (kEnabled) {
      if (step_++ < from_) {
        std::copy(action, action + Plant::kAct, last_.begin());
        return;
      }
      float obs[Plant::kObs];
      p.observe(obs);
      for (int i = 0; i < Plant::kObs; ++i)
        lo_[i] = std::min(lo_[i], obs[i]), hi_[i] = std::max(hi_[i], obs[i]);
      for (int i = 0; i < Plant::kAct; ++i)
        moved_[i] += std::abs(action[i] - last_[i]), last_[i] = action[i];
      std::array<double, Plant::kStateSignals.size()> x{};
      p.getState(x.data());
      samples_.push_back(x[static_cast<size_t>(signal_)]);
    }
  }
  void end(const Plant& p, bool terminated, std::optional<HoldRecord>& out) {
    if constexpr (kEnabled) {
      HoldSpec spec = p.holdSpec();
      HoldRecord r;
      r.complete = !terminated && !samples_.empty();
      if (r.complete) {
        for (int i = 0; i < Plant::kObs; ++i)
          r.obsPeakToPeak.push_back(static_cast<double>(hi_[i]) - lo_[i]);
        auto [mn, mx] = std::minmax_element(samples_.begin(), samples_.end());
        r.peakToPeak = *mx - *mn;
        for (int i = 0; i < Plant::kAct; ++i)
          r.actionStep.push_back(moved_[i] / static_cast<double>(samples_.size()));
        detail::judgeOscillation(samples_, controlPeriod(p), spec.peakToPeak, r);
        r.holds = r.peakToPeak <= spec.peakToPeak;
        for (size_t i = 0; i < spec.actionStep.size() && i < r.actionStep.size(); ++i)
          if (spec.actionStep[i] > 0 && r.actionStep[i] > spec.actionStep[i]) r.holds = false;
      }
      out = std::move(r);
    } else {
      (void)p, (void)terminated, (void)out;
    }
  }
};

} // namespace shiftlaw::sim
