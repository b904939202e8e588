// shiftlaw distill as a library: teacher data (rollout CSV) -> a sparse polynomial student,
// quantised (post-training, or quantisation-aware), written as a .law the compiler takes and
// a JSON record (DESIGN 1.1). Episodes, not time steps, are split between fit and test.
#pragma once

#include "sim/plant_setup.h"
#include "sim/plants/registry.h"
#include "trainer/sindy/dataset.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/local_gains.h"
#include "trainer/sindy/optimizers.h"
#include "trainer/sindy/quantize.h"
#include "trainer/sindy/refine.h"
#include "trainer/sindy/saturation.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shiftlaw::sindy {

struct DistillOptions {
  std::string data;
  const Dataset* dataset = nullptr; ///< already read (a search reads the CSV once); else `data`
  std::vector<std::string> inputs, targets;
  std::string library = "poly:3";
  FitOptions fit;
  std::vector<std::pair<std::string, double>> fix; ///< TERM=VALUE (ConstrainedSR3 equality)
  struct Bound {
    std::string term; ///< a feature name, or "*" for every feature
    double lo, hi;
  };
  std::vector<Bound> bounds; ///< TERM=LO:HI (ConstrainedSR3 bounds, NLopt SLSQP)
  Quantizer quant;
  bool qat = false;
  std::optional<sim::EnvId> env; ///< for the law's input and output ranges
  sim::PlantSetup plant;         ///< how `env` runs in closed loop (refine, search, DAgger)
  /// More set-ups the closed-loop score (the search's ranking, the refinement) averages over
  /// beside `plant`: harder ones (a longer delay), so the student keeps a stability margin that
  /// `plant` on a few dozen training seeds would not show.
  std::vector<sim::PlantSetup> marginPlants;
  /// `plant`, then `marginPlants`.
  std::vector<sim::PlantSetup> scoredPlants() const;
  double testFraction = 0.2; ///< the last episodes, held out
  /// > 1: K-fold cross-validation over the fitting episodes (contiguous groups of episodes;
  /// each fold refitted on the others with the same settings, no refinement).
  int folds = 0;
  bool dropRedundant = true; ///< Library::withoutRedundant before fitting (off: PySINDy parity)
  /// Hardware-cost regulariser: each feature's threshold is scaled by 1 + costWeight x (the
  /// multiplies the compiler needs for that monomial alone), so costly terms must earn more.
  double costWeight = 0;
  /// Saturation-aware fit (saturation.h): teacher actions at a bound of the target's range
  /// are censored, not targets. Needs the action range (`env`). The MSEs then measure the
  /// saturated output, as the hardware computes it.
  bool saturationAware = false;
  double saturationMargin = 0.005;
  /// Closed-loop refinement (refine.h) of the fitted support on these training seeds (empty:
  /// none); needs `env`. With a quantiser it ends quantised (closed-loop QAT).
  std::vector<uint64_t> refineSeeds;
  int refineEvaluations = 2000;
  /// The refinement keeps every law it tries within these (RefineOptions::stability), on
  /// `plant`; the student search also rejects candidates outside them.
  sim::StabilityLimit stability;
  /// Vehicles the search's ranking and the refinement judge by linear stability beside the
  /// simulated score (RefineOptions::population).
  sim::StabilityPopulation population;
  /// The search's and the refinement's chatter term (sim::searchScore).
  double chatterWeight = 0;
  /// The teacher's output and gain at the plant's operating point: the fitted coefficients are
  /// moved the least that gives them these (local_gains.h) before quantising (post-training,
  /// since a QAT refit would undo it) and before the refinement starts from them.
  std::optional<LocalTarget> localTarget;
  unsigned threads = 1;
};

struct DistillResult {
  Library library;
  MatrixXd coef;      ///< the fit (targets x features)
  MatrixXd quantized; ///< what the law holds (== coef without --quant)
  FitResult fit;
  double mse = 0, testMse = 0, ptqMse = 0, qatMse = 0, quantizedTestMse = 0;
  double quantizedMse = 0; ///< fit MSE of what the law holds (quantised, refined)
  int nonzeros = 0;
  std::optional<RefineResult> refined;
  /// K-fold: per fold, the held-out MSE of the float fit and of the quantised law.
  std::vector<double> foldMse, foldQuantizedMse;
  std::vector<SaturatedFit> saturation; ///< per target, when saturation-aware (the float fit)
  /// With a local target: the fit's value and gain at the point (localBehaviour) before the
  /// match, and the law's (quantised, refined) at the end.
  Eigen::MatrixXd localFitted, localLaw;
  std::vector<std::pair<double, double>> inputRanges, targetRanges;
  /// Why no episode was held out, e.g. "the data has 1 episode" ("" when some were). The
  /// held-out MSEs are then not measured: 0 here, null in the JSON.
  std::string noHeldOut;
  size_t fitRows = 0, testRows = 0;
  std::string lawText;
  /// The JSON record (features, coefficients, fit statistics, parameters); callers may add
  /// keys (DAgger adds "dagger") before json() prints it.
  nlohmann::ordered_json record;
  std::string json() const;
};

/// "held-out MSE 0.0123", or "no held-out episodes (the data has 1 episode)".
std::string heldOutSummary(const DistillResult& result, double heldOutMse);
/// The law's fit and held-out MSE; for a quantised or refined law its own, then the float
/// fit's in brackets (the .law's first line and distill's summary).
std::string mseSummary(const DistillOptions& options, const DistillResult& result);

DistillResult distill(const DistillOptions& options);

/// The compiler's cost of each feature: DSP multiplies to build the monomial on its own
/// (compiler/passes/factor.h's product DAG; 0 for degree <= 1).
std::vector<int> featureMultiplies(const Library& library);

/// The student as a law: the polynomial with its (exact, for quantised values) coefficients.
std::string lawText(const Library& library, const MatrixXd& coef,
                    const std::vector<std::string>& targets,
                    const std::vector<std::pair<double, double>>& inputRanges,
                    const std::vector<std::pair<double, double>>& targetRanges,
                    const std::string& comment);

} // namespace shiftlaw::sindy
