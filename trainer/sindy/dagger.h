// DAgger for students (Ross, Gordon and Bagnell, 2011). A student's small errors take the
// plant to states the teacher never visits, so the teacher's own episodes hold no data there.
// Each round fits a student, lets it drive the plant while the teacher's actions are
// recorded on the states it visits, adds those rows and fits again. The round whose student
// did best while driving is kept.
#pragma once

#include "trainer/sindy/distill.h"

#include <cstdint>
#include <string>
#include <vector>

namespace shiftlaw::sindy {

struct DaggerOptions {
  std::string teacher;         ///< a policy directory (train's DIR/best)
  int rounds = 3;              ///< data collections; rounds + 1 fits
  int episodes = 50;           ///< student-driven episodes per round (the same starts each round)
  uint64_t firstSeed = 200000; ///< away from the report seeds 0..999 and rollout's 100000
};

struct DaggerRound {
  long samples = 0;             ///< rows the fit saw
  int terms = 0;                ///< nonzeros of the law
  double studentReturn = 0;     ///< mean return while the student drove (its law as written)
  Eigen::MatrixXd coefficients; ///< the law's (targets x features)
};

struct DaggerResult {
  DistillResult best;
  std::vector<DaggerRound> rounds;
  size_t bestRound = 0;
};

/// `base` needs `env` (the teacher's plant) and the data's columns named as rollout writes
/// them (episode, step, observations, norm_ observations, actions).
DaggerResult distillWithDagger(const DistillOptions& base, const DaggerOptions& options);

} // namespace shiftlaw::sindy
