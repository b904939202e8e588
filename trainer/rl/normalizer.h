// Observation and reward normalisation with SB3 VecNormalize semantics: running mean and
// variance (parallel-variance update, initial count 1e-4), (x - mean) / sqrt(var + 1e-8)
// clipped to +-10; reward scaling by the running std of the discounted return. Frozen at
// evaluation and saved with the policy.
#pragma once

#include <Eigen/Dense>

#include <vector>

namespace shiftlaw::rl {

class RunningMeanStd {
public:
  explicit RunningMeanStd(int size = 0, double epsilon = 1e-4)
      : mean(Eigen::VectorXd::Zero(size)), var(Eigen::VectorXd::Ones(size)), count(epsilon) {}

  /// One batch, samples in columns.
  void update(const Eigen::MatrixXd& batch);

  Eigen::VectorXd mean, var;
  double count;
};

struct NormalizerSettings {
  bool observations = false, rewards = false;
  double clipObs = 10, clipReward = 10, epsilon = 1e-8, gamma = 0.99;
};

class Normalizer {
public:
  Normalizer() = default;
  Normalizer(int obsSize, int envs, NormalizerSettings s)
      : settings(s), obs(obsSize), ret(1), returns_(Eigen::VectorXd::Zero(envs)) {}

  /// Training: updates the statistics with one observation per env (columns), then normalises.
  void observeTraining(Eigen::MatrixXd& observations);
  /// Normalises in place with the frozen statistics.
  void normalize(float* x, int n) const;
  void normalize(Eigen::MatrixXd& observations) const;
  /// Training: scales the rewards of one step (one per env) and tracks the returns.
  void scaleRewards(Eigen::VectorXd& rewards, const std::vector<bool>& done);

  NormalizerSettings settings;
  RunningMeanStd obs, ret;

private:
  Eigen::VectorXd returns_;
};

} // namespace shiftlaw::rl
