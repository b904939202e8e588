// Closed-loop refinement of a student: SINDy picks the terms from the teacher's data, then the
// coefficients of those terms are tuned for what the student is for, the plant's return.
// Action-matching is a proxy: a polynomial that is off by a little everywhere can still fail
// a swing-up, because small errors compound in closed loop. Here the support
// stays fixed and NLopt (derivative free; the return is piecewise smooth in the
// coefficients) maximises the mean return (sim::searchScore) over training seeds, disjoint from the
// seeds results are reported on: a global search (CRS2) inside the coefficient box, then a local
// polish (Subplex).
//
// With a quantiser the refinement is quantisation-aware in closed loop: the largest free
// coefficient is quantised and frozen, the others are tuned again, until all are quantised.
#pragma once

#include "sim/analysis/population_stability.h"
#include "sim/analysis/stability_gate.h"
#include "sim/controllers.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/quantize.h"

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace shiftlaw::sindy {

struct RefineOptions {
  sim::EnvId env = sim::kDefaultEnv;
  /// The set-ups the score averages over, each on `seeds` (sim::meanScore).
  std::vector<sim::PlantSetup> plants{sim::PlantSetup{}};
  std::vector<uint64_t> seeds;  ///< training episodes (keep them apart from the report seeds)
  int globalEvaluations = 2000; ///< global search (CRS2) of the float coefficients
  int localEvaluations = 400;   ///< local polish (Subplex)
  int evaluationsPerFreeze = 0; ///< after each quantised freeze (0: local / terms, >= 20)
  double bound = 0; ///< |coefficient| limit (0: the quantiser's largest value, else 128)
  uint32_t rngSeed = 0;
  Quantizer quant; ///< none: float refinement only
  bool qat = true; ///< with quant: closed-loop QAT; false: round the float refinement (PTQ)
  /// Every coefficient set tried must pass this on plants.front() (sim::checkStability), else it
  /// scores kUnstableScore less its excess: the tuning never trades damping for return.
  sim::StabilityLimit stability;
  /// The score less populationCost for each of these vehicles the law's linear loop does not
  /// hold (sim::PopulationModel), so the tuning keeps the margin hundreds of perturbed vehicles
  /// need, which a few dozen simulated ones would not show. Null: none.
  std::shared_ptr<const sim::PopulationModel> population;
  double populationCost = 0;
  double chatterWeight = 0; ///< sim::searchScore's: the hold window's mean |du| a step costs this
  unsigned threads = 1;
};

struct RefineResult {
  Eigen::MatrixXd coef; ///< targets x features, quantised when a quantiser is given
  /// The search score (sim::searchScore, with the chatter term, less the population's
  /// penalty) of the starting coefficients (float law), after the float tuning, and after the
  /// quantised refinement.
  double before = 0;
  double afterFloat = 0, after = 0;
  int evaluations = 0;
};

/// The student as a controller: the polynomial in double, inputs clamped to their ranges and
/// outputs clipped to theirs (the law as written, as eval --mode float runs it).
sim::FloatLaw studentLaw(const Library& library, const Eigen::MatrixXd& coef,
                         const std::vector<std::pair<double, double>>& inputRanges,
                         const std::vector<std::pair<double, double>>& targetRanges);

/// The mean closed-loop search score (sim::searchScore: the return, and for the DelFly an
/// unsettled episode counted as a fall) of the polynomial (clamped inputs, clipped outputs, in
/// double) over `seeds`, averaged over `plants`.
double polynomialScore(sim::EnvId env, const Library& library, const Eigen::MatrixXd& coef,
                       const std::vector<std::pair<double, double>>& inputRanges,
                       const std::vector<std::pair<double, double>>& targetRanges,
                       const std::vector<uint64_t>& seeds, unsigned threads,
                       const std::vector<sim::PlantSetup>& plants = {sim::PlantSetup{}},
                       double chatterWeight = 0);

/// A bound on |feature| over the input box: the unit the refinement moves its coefficient in
/// (a unit step changes the action by about as much for every term).
double featureScale(const Feature& feature, const std::vector<std::pair<double, double>>& ranges);

/// What a coefficient set that fails RefineOptions::stability scores (less 1000 x its excess):
/// below any return a plant pays, so any stable law beats it.
inline constexpr double kUnstableScore = -1e7;

/// polynomialScore less the population's penalty, or kUnstableScore - 1000 x excess where the
/// law fails `o.stability`.
double gatedScore(const Library& library, const Eigen::MatrixXd& coef,
                  const std::vector<std::pair<double, double>>& inputRanges,
                  const std::vector<std::pair<double, double>>& targetRanges,
                  const RefineOptions& o);

RefineResult refineClosedLoop(const Library& library, const Eigen::MatrixXd& coef,
                              const std::vector<std::pair<double, double>>& inputRanges,
                              const std::vector<std::pair<double, double>>& targetRanges,
                              const RefineOptions& options);

} // namespace shiftlaw::sindy
