// Students that hold the plant as their teacher does (issue 31): a fit dominated by a swing-up
// never learns the few numbers that decide whether the law holds the operating point, its gain
// there. For a fixed library the law's output and gain at the point are linear in the
// coefficients (the features' values and derivatives there, through the plant's observation),
// so the least change of the fitted coefficients that gives them the teacher's is a
// minimum-norm solve. The change stays on the law's own terms: sparsity is the fit's.
#pragma once

#include "sim/analysis/linearize.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"
#include "trainer/rl/policy.h"
#include "trainer/sindy/library.h"

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sindy {

/// What the student should do at the plant's operating point.
struct LocalTarget {
  sim::ObservationMap map; ///< the observation there and its derivative by each state
  /// Per law output: its value at the point, and d output / d state (targets x map.states).
  std::vector<double> output;
  Eigen::MatrixXd gain;
};

/// The target a teacher sets: its gain where its own loop comes to rest near the plant's
/// operating point (sim::loopEquilibrium), with the plant's action at the point itself. None,
/// with the reason in `why`, where the plant has no linear analysis or the teacher's own loop
/// there has a spectral radius above `maxSpectralRadius` (> 0; a teacher that does not hold
/// still is no one to copy).
std::optional<LocalTarget> teacherTarget(const rl::Policy& teacher, sim::EnvId env,
                                         const sim::PlantSetup& plant, double maxSpectralRadius,
                                         std::string& why);

/// The law's value (column 0) and gain (the rest) at the point: targets x (1 + states).
Eigen::MatrixXd localBehaviour(const Library& library, const Eigen::MatrixXd& coef,
                               const sim::ObservationMap& map);

/// `coef` (targets x features) changed on its nonzero entries only, by the least change in
/// each feature's units (the change times `featureScale`, the feature's magnitude on the input
/// box), so that localBehaviour equals the target's. Where the law's terms cannot reach it
/// (no term that moves with a state), the least-squares nearest.
Eigen::MatrixXd matchLocalBehaviour(const Library& library, const Eigen::MatrixXd& coef,
                                    const LocalTarget& target,
                                    const std::vector<double>& featureScale);

} // namespace shiftlaw::sindy
