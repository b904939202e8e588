// The closed loop about an operating point, linearised: what a control engineer reads before
// flying a law. The plant's step about the point is x+ = A x + B u and the law, composed with
// the plant's observation, is u = L x (both in deviations from the point, linearise.h); the
// loop's state matrix is A + B L, or with the command delayed d control steps, the same with
// the d commands in flight as states. From it: the eigenvalues and spectral radius (below 1:
// stable), the gain margins (the factors on the law's output at which the radius reaches 1),
// the delay margin, and what a bounded error on the law's output (the hardware's proven
// rounding bound) can do to each state.
#pragma once

#include <Eigen/Dense>

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// The plant's step about its operating point, and the law's gain there.
struct LinearLoop {
  Eigen::MatrixXd A; ///< states x states: d step / d state
  Eigen::MatrixXd B; ///< states x actions: d step / d action
  Eigen::MatrixXd L; ///< actions x states: d law(observe(state)) / d state
  /// The states A's rows are (the plant's, without its neutral ones), and the neutral states
  /// set apart: modes nothing observes or depends on, such as a horizontal position.
  std::vector<std::string> states, units, neutral;
  int delay = 0;        ///< control steps the plant delays each command (its scenario's)
  double controlDt = 0; ///< s per control step (0: the plant has no time base)
};

/// The loop's state matrix with the law's output scaled by `gain` and delayed `delay` control
/// steps: the state is (x, the commands in flight, newest first), size states + delay x actions.
Eigen::MatrixXd closedLoopMatrix(const LinearLoop& loop, int delay = 0, double gain = 1);

/// How an error on the law's outputs enters closedLoopMatrix(loop, delay): the column of each
/// output (an error on the command is delayed with it).
Eigen::MatrixXd outputErrorMatrix(const LinearLoop& loop, int delay = 0);

/// A spectral radius this close to 1 is marginal, not stable: the linearisation's central
/// differences are good to about 1e-10, and a loop this slow does not settle in any episode.
inline constexpr double kMarginalTolerance = 1e-7;
inline bool isStable(double spectralRadius) {
  return spectralRadius < 1 - kMarginalTolerance;
}

/// Eigenvalues, largest modulus first (ties: by argument, for a stable order).
std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& m);
double spectralRadius(const Eigen::MatrixXd& m);

/// The largest gain factor the up-margin search tries, and the longest delay, in control
/// steps, the delay-margin search tries.
inline constexpr double kMaxGainFactor = 1000;
inline constexpr int kMaxDelaySteps = 200;

struct Margins {
  /// The factors on the law's output, below and above 1, at which the spectral radius reaches
  /// 1; none where the loop stays stable all the way (down to 0, or up to kMaxGainFactor).
  /// Both none when the loop is not stable at 1.
  std::optional<double> gainDown, gainUp;
  /// The longest command delay, in control steps (the plant's own included), with the loop
  /// stable at every delay up to it; -1 when the loop is not stable without any,
  /// kMaxDelaySteps when it stays stable.
  int delaySteps = -1;
  bool delayUnbounded() const { return delaySteps >= kMaxDelaySteps; }
};
/// The gain margins at the plant's own delay (loop.delay), and the delay margin.
Margins margins(const LinearLoop& loop);

/// With an error of at most `bound[j]` on output j at every step, forever, the largest
/// deviation of each state from the operating point, at the plant's own delay: the sum over k
/// of |(A_cl^k B_e)| bound (the l1 norm of the loop's impulse response, which a sign-matched
/// error sequence attains). Infinite when the loop is not stable.
std::vector<double> disturbanceBound(const LinearLoop& loop, const std::vector<double>& bound);

} // namespace shiftlaw::sim
