#include "trainer/rl/twin_critics.h"

namespace shiftlaw::rl {

TwinCritics::TwinCritics(int nObs, int nAct, const std::vector<int>& net, double learningRate,
                         Rng& rng, ForkJoin& fj)
    : fj_(fj) {
  for (Critic& c : critic_) {
    c.net = Mlp({nObs + nAct, net, 1, Activation::ReLU});
    c.net.initPyTorch(rng);
    c.target = c.net;
    c.opt = Adam(c.net.params.size(), learningRate);
  }
}

void TwinCritics::setInput(const Matrix& obs, const Matrix& actions) {
  input_.resize(obs.rows() + actions.rows(), obs.cols());
  input_.topRows(obs.rows()) = obs;
  input_.bottomRows(actions.rows()) = actions;
}

const Vector& TwinCritics::targetMin(const Matrix& obs, const Matrix& actions) {
  setInput(obs, actions);
  forBoth([&](Critic& c) { c.target.predict(input_, c.targetScratch); });
  min_ = critic_[0]
             .targetScratch.layer.back()
             .row(0)
             .cwiseMin(critic_[1].targetScratch.layer.back().row(0))
             .transpose();
  return min_;
}

double TwinCritics::step(const Matrix& obs, const Matrix& actions, const Vector& y, float scale) {
  setInput(obs, actions);
  const float invB = 1.0f / static_cast<float>(input_.cols());
  forBoth([&](Critic& c) {
    c.net.zeroGrad();
    c.dOut = c.net.forward(input_) - y.transpose();
    c.loss = scale * c.dOut.squaredNorm() * invB;
    c.dOut *= 2.0f * scale * invB;
    c.net.backwardParams(c.dOut);
    c.opt.step(c.net.params, c.net.grads);
  });
  return critic_[0].loss + critic_[1].loss;
}

const Matrix& TwinCritics::minQActionGradient(const Matrix& obs, const Matrix& actions) {
  setInput(obs, actions);
  forBoth([&](Critic& c) { c.net.forward(input_); });
  // The smaller Q takes the whole gradient, Q1 on ties (torch.min's backward).
  const float invB = 1.0f / static_cast<float>(input_.cols());
  pick1_ = (critic_[0].net.output().array() <= critic_[1].net.output().array()).cast<float>();
  critic_[0].dOut = -pick1_ * invB;
  critic_[1].dOut = -(1.0f - pick1_.array()).matrix() * invB;
  forBoth([&](Critic& c) { c.net.inputGradient(c.dOut); });
  const long nAct = actions.rows();
  actionGrad_ = critic_[0].net.lastInputGradient().bottomRows(nAct) +
                critic_[1].net.lastInputGradient().bottomRows(nAct);
  return actionGrad_;
}

const Matrix& TwinCritics::q1ActionGradient(const Matrix& obs, const Matrix& actions) {
  setInput(obs, actions);
  Critic& c = critic_[0];
  c.net.forward(input_);
  c.dOut = Matrix::Constant(1, input_.cols(), -1.0f / static_cast<float>(input_.cols()));
  actionGrad_ = c.net.inputGradient(c.dOut).bottomRows(actions.rows());
  return actionGrad_;
}

void TwinCritics::updateTargets(double tau) {
  forBoth([&](Critic& c) { polyak(c.target.params, c.net.params, tau); });
}

} // namespace shiftlaw::rl
