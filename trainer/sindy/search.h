// Student search (issue 6, item 4): a grid of libraries, thresholds and quantisation modes,
// ranked not by action MSE but by the closed-loop return of each quantised law compiled to
// bit-exact fixed point (the numbers the hardware produces), over fixed evaluation seeds.
// Ties go to fewer terms, then to fewer DSP multiplies. Optionally the best few are then
// refined in closed loop (refine.h) and ranked again with the others, on the same seeds.
#pragma once

#include "support/progress.h"
#include "trainer/sindy/distill.h"

#include <string>
#include <vector>

namespace shiftlaw::sindy {

struct Candidate {
  std::string library;
  std::string optimizer = "stlsq"; ///< stlsq | csr3 (FitOptions::optimizer)
  double threshold = 0, alpha = 0;
  double bound = 0; ///< > 0: every coefficient within [-bound, bound] (csr3)
  bool normalizeColumns = false, qat = false;
  bool refined = false; ///< tuned in closed loop (refine.h) after the first ranking
  int terms = 0, multiplies = 0;
  double mse = 0, ret = 0; ///< fit MSE of the quantised law; mean closed-loop return
  /// The loop's spectral radius where the law holds the plant (sim::checkStability), as written
  /// and as the hardware implements it; 0 where the plant has no linear analysis.
  double spectralRadius = 0, fixedSpectralRadius = 0;
  /// Of base.population's vehicles, those the fixed-point law's linear loop does not hold
  /// (sim::populationStability); `ret` is already less their penalty. -1: no population.
  int unstableVehicles = -1;
  bool compiled = false; ///< compiled and ran in closed loop (`ret` is its score)
  bool ok = false;       ///< compiled, ran, and passed the stability check
  std::string error;     ///< why it could not be compiled or evaluated, or was rejected
  std::string law;
};

struct SearchOptions {
  DistillOptions base;             ///< data, inputs, targets, quantiser, env (required)
  std::string grid = "thesis";     ///< thesis | students
  std::vector<Candidate> points;   ///< non-empty: these candidates instead of `grid`
  std::vector<uint64_t> evalSeeds; ///< closed-loop episodes (default 0..199)
  int maxTerms = 0;                ///< > 0: skip larger laws
  /// Candidates outside base.stability, as written or as implemented, are rejected (their
  /// return is still measured and tabulated); refinement starts from the best compiled ones
  /// whether stable or not, since it is what can make them so.
  int maxDsps = 0; ///< > 0: skip laws that need more DSP blocks than this on `target`
  std::string target = "generic"; ///< the candidates compile for it (its DSP port widths)
  /// > 0: refine the best `refineTop` candidates in closed loop on `base.refineSeeds` (kept
  /// apart from evalSeeds) and rank them with the rest.
  int refineTop = 0;
  unsigned threads = 1;
  /// Candidates fitted and run (the refined ones count again), with the best return so far.
  ProgressCallback onProgress;
};

/// n values from lo to hi evenly spaced in log10, both ends included (numpy.logspace).
std::vector<double> logspace(double lo, double hi, int n);

/// Every candidate, best first (failed ones last).
std::vector<Candidate> searchStudents(const SearchOptions& options);

/// Markdown table of the candidates.
std::string candidateTable(const std::vector<Candidate>& candidates, size_t rows);

} // namespace shiftlaw::sindy
