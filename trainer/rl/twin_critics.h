// SAC's and TD3's twin Q networks on [obs; action], with their Polyak targets and optimisers.
//
// The two critics never read each other's state, so with a two-thread ForkJoin each pass runs
// them side by side, the first on the caller and the second on the helper; losses are summed
// in a fixed order afterwards. Every buffer keeps its size from step to step.
#pragma once

#include "trainer/rl/adam.h"
#include "trainer/rl/fork_join.h"
#include "trainer/rl/mlp.h"

#include <array>
#include <vector>

namespace shiftlaw::rl {

class TwinCritics {
public:
  /// PyTorch initialisation, Q1 then Q2 from `rng`.
  TwinCritics(int nObs, int nAct, const std::vector<int>& net, double learningRate, Rng& rng,
              ForkJoin& fj);

  /// min(Q1', Q2') of the target networks, per sample.
  const Vector& targetMin(const Matrix& obs, const Matrix& actions);

  /// One Adam step of each critic on scale * mean((Q_i - y)^2); returns the summed loss.
  double step(const Matrix& obs, const Matrix& actions, const Vector& y, float scale);

  /// d/d(actions) of -mean_j min(Q1, Q2)(obs_j, a_j), SAC's actor loss through the critics;
  /// their parameters and gradients are untouched. nAct x batch.
  const Matrix& minQActionGradient(const Matrix& obs, const Matrix& actions);

  /// d/d(actions) of -mean_j Q1(obs_j, a_j), TD3's actor loss. nAct x batch.
  const Matrix& q1ActionGradient(const Matrix& obs, const Matrix& actions);

  /// target <- tau * online + (1 - tau) * target, for both.
  void updateTargets(double tau);

private:
  struct Critic {
    Mlp net, target;
    Adam opt;
    Mlp::Scratch targetScratch;
    Matrix dOut; ///< dLoss/dQ for the current pass
    double loss = 0;
  };
  template <class F> void forBoth(F&& f) {
    fj_.both([&] { f(critic_[0]); }, [&] { f(critic_[1]); });
  }
  void setInput(const Matrix& obs, const Matrix& actions);

  std::array<Critic, 2> critic_;
  ForkJoin& fj_;
  Matrix input_;      ///< [obs; actions]
  Vector min_;        ///< targetMin's result
  Matrix pick1_;      ///< 1 where Q1 <= Q2
  Matrix actionGrad_; ///< the action gradients' result
};

} // namespace shiftlaw::rl
