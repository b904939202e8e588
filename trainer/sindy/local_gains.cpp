#include "trainer/sindy/local_gains.h"

#include "sim/analysis/loop_analysis.h"
#include "support/diagnostics.h"
#include "trainer/rl/evaluate.h"

#include <fmt/format.h>

namespace shiftlaw::sindy {

using Eigen::MatrixXd;

namespace {

/// Each feature's value (column 0) and derivative by each state at the point: features x
/// (1 + states), the features differentiated on the observation, times d obs / d state.
MatrixXd featureBehaviour(const Library& library, const sim::ObservationMap& map) {
  const long inputs = static_cast<long>(map.obs.size());
  MatrixXd at(1, inputs);
  for (long i = 0; i < inputs; ++i)
    at(0, i) = map.obs[static_cast<size_t>(i)];
  MatrixXd value = library.evaluate(at); // 1 x features
  const long nf = value.cols();
  MatrixXd dPhi(nf, inputs);
  for (long i = 0; i < inputs; ++i) {
    double h = sim::kDifferenceStep * std::max(1.0, std::abs(at(0, i)));
    MatrixXd plus = at, minus = at;
    plus(0, i) += h;
    minus(0, i) -= h;
    dPhi.col(i) = (library.evaluate(plus) - library.evaluate(minus)).row(0).transpose() / (2 * h);
  }
  MatrixXd out(nf, 1 + map.dObs.cols());
  out.col(0) = value.row(0).transpose();
  out.rightCols(map.dObs.cols()) = dPhi * map.dObs;
  return out;
}

} // namespace

std::optional<LocalTarget> teacherTarget(const rl::Policy& teacher, sim::EnvId env,
                                         const sim::PlantSetup& plant, double maxSpectralRadius,
                                         std::string& why) {
  if (teacher.registeredPlant() != env)
    userError(nullptr, {}, "E-usage",
              fmt::format("the teacher was trained on {}, not {}",
                          sim::envName(teacher.registeredPlant()), sim::envName(env)));
  std::optional<sim::LoopFigures> figures = sim::withPlant(env, plant, [&](auto p) {
    return sim::controllerFigures(p, rl::observationController(teacher));
  });
  std::optional<sim::ObservationMap> map = sim::observationMapAt(env, plant);
  if (!figures || !map) {
    why = fmt::format("{} has no linear analysis", sim::envName(env));
    return std::nullopt;
  }
  if (figures->spectralRadius > maxSpectralRadius) {
    why = fmt::format("the teacher's own loop has spectral radius {:.4f} > {:g}",
                      figures->spectralRadius, maxSpectralRadius);
    return std::nullopt;
  }
  why = fmt::format("the teacher's gain where it rests (spectral radius {:.4f}) is the "
                    "student's at {}",
                    figures->spectralRadius, map->point.name);
  return LocalTarget{*map, map->point.action, figures->gain};
}

MatrixXd localBehaviour(const Library& library, const MatrixXd& coef,
                        const sim::ObservationMap& map) {
  return coef * featureBehaviour(library, map);
}

MatrixXd matchLocalBehaviour(const Library& library, const MatrixXd& coef,
                             const LocalTarget& target, const std::vector<double>& featureScale) {
  MatrixXd behaviour = featureBehaviour(library, target.map); // features x (1 + states)
  MatrixXd out = coef;
  for (long t = 0; t < coef.rows(); ++t) {
    std::vector<long> support;
    for (long f = 0; f < coef.cols(); ++f)
      if (coef(t, f) != 0) support.push_back(f);
    if (support.empty()) continue;
    const long k = static_cast<long>(support.size()), rows = behaviour.cols();
    // D: constraints x support, in scaled coefficients y = change x scale.
    MatrixXd D(rows, k);
    for (long j = 0; j < k; ++j) {
      long f = support[static_cast<size_t>(j)];
      double scale = featureScale.empty() ? 1.0 : featureScale[static_cast<size_t>(f)];
      D.col(j) = behaviour.row(f).transpose() / scale;
    }
    Eigen::VectorXd want(rows);
    want(0) = target.output[static_cast<size_t>(t)];
    want.tail(rows - 1) = target.gain.row(t).transpose();
    Eigen::VectorXd have = (coef.row(t) * behaviour).transpose();
    // The minimum-norm solution of D y = want - have (complete orthogonal decomposition: exact
    // where D has full row rank, least squares where it does not).
    Eigen::VectorXd y = D.completeOrthogonalDecomposition().solve(want - have);
    for (long j = 0; j < k; ++j) {
      long f = support[static_cast<size_t>(j)];
      double scale = featureScale.empty() ? 1.0 : featureScale[static_cast<size_t>(f)];
      out(t, f) += y(j) / scale;
    }
  }
  return out;
}

} // namespace shiftlaw::sindy
