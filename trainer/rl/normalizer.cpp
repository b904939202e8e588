#include "trainer/rl/normalizer.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::rl {

void RunningMeanStd::update(const Eigen::MatrixXd& batch) {
  double n = static_cast<double>(batch.cols());
  Eigen::VectorXd batchMean = batch.rowwise().mean();
  Eigen::VectorXd batchVar =
      (batch.colwise() - batchMean).array().square().rowwise().sum() / n; // population
  Eigen::VectorXd delta = batchMean - mean;
  double total = count + n;
  mean += delta * (n / total);
  Eigen::VectorXd m2 = var * count + batchVar * n + delta.cwiseProduct(delta) * (count * n / total);
  var = m2 / total;
  count = total;
}

void Normalizer::observeTraining(Eigen::MatrixXd& observations) {
  if (!settings.observations) return;
  obs.update(observations);
  normalize(observations);
}

void Normalizer::normalize(Eigen::MatrixXd& o) const {
  if (!settings.observations) return;
  for (long j = 0; j < o.cols(); ++j)
    for (long i = 0; i < o.rows(); ++i)
      o(i, j) = std::clamp((o(i, j) - obs.mean(i)) / std::sqrt(obs.var(i) + settings.epsilon),
                           -settings.clipObs, settings.clipObs);
}

void Normalizer::normalize(float* x, int n) const {
  if (!settings.observations) return;
  for (int i = 0; i < n; ++i) {
    double v = (static_cast<double>(x[i]) - obs.mean(i)) / std::sqrt(obs.var(i) + settings.epsilon);
    x[i] = static_cast<float>(std::clamp(v, -settings.clipObs, settings.clipObs));
  }
}

void Normalizer::scaleRewards(Eigen::VectorXd& rewards, const std::vector<bool>& done) {
  if (!settings.rewards) return;
  returns_ = returns_ * settings.gamma + rewards;
  ret.update(returns_.transpose());
  double scale = std::sqrt(ret.var(0) + settings.epsilon);
  for (long i = 0; i < rewards.size(); ++i) {
    rewards(i) = std::clamp(rewards(i) / scale, -settings.clipReward, settings.clipReward);
    if (done[static_cast<size_t>(i)]) returns_(i) = 0;
  }
}

} // namespace shiftlaw::rl
