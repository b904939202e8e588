// The stages' results as types: one struct per file the report and the later stages read
// (pipeline/stages.h lists the files), each with its JSON reading (and, for the files a pipeline
// stage writes itself, its writing) in pipeline/stage_results*.cpp. The JSON keys live there
// and only there; every other reader uses the fields, so a misspelt key is a compile error and a
// missing one a clear "stage file lacks key" error, not a JSON exception in the middle of a
// table.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {
struct VerifyResult;
}

namespace shiftlaw::pipeline {

using Json = nlohmann::ordered_json;

/// A measurement that may be missing: null in the JSON (not run, not finite, not placed).
using Number = std::optional<double>;
/// A count that may be missing.
using Count = std::optional<long>;

/// train/results.json (trainer/rl/experiment.cpp writes it).
struct TrainResult {
  struct Run {
    std::string name, algo;
    long steps = 0;
    double seconds = 0;
    bool diverged = false;
    Number selectMean, selectStd;
  };
  /// An algorithm's best run by the selection seeds, then evaluated on the report seeds.
  struct Best {
    std::string algo, run;
    double selectMean = 0, reportMean = 0, reportStd = 0;
  };
  std::string teacher; ///< the selected run's name
  std::string preset, selectSeeds;
  std::vector<Run> runs;
  std::vector<Best> bestPerAlgo; ///< in the file's order
  /// The run called `name`; an internal error when there is none.
  const Run& run(const std::string& name) const;
  /// The teacher's algorithm ("sac"); empty when no run has the teacher's name.
  std::string teacherAlgo() const;
  static TrainResult read(const Json& j);
};

/// distill/candidates.json: every student the search tried, best first.
struct CandidatesResult {
  struct Candidate {
    std::string library;
    double threshold = 0, alpha = 0;
    bool normalizeColumns = false, qat = false, refined = false;
    int terms = 0, multiplies = 0;
    double mse = 0;
    Number ret; ///< closed-loop return on the ranking seeds; null when it did not run
    /// The linearised loop's spectral radius as written and in fixed point; null where the
    /// plant has no linear analysis or the law did not compile.
    Number spectralRadius, fixedSpectralRadius;
    /// The recipe's population vehicles the fixed-point law's linear loop does not hold; null
    /// without a population (sindy::Candidate::unstableVehicles).
    Count unstableVehicles;
    bool ok = false; ///< ran and passed the recipe's stability limits (error says why not)
    std::string error, law;
  };
  std::string rankSeeds, quant;
  std::vector<Candidate> candidates;
  static CandidatesResult read(const Json& j);
  Json json() const;
};

/// compile/report.json, the parts the run reads (compiler/driver/report.cpp writes it).
struct DesignResult {
  struct Term {
    std::string output, monomial;
    double coefficient = 0, implemented = 0;
    int signedDigits = 0;
  };
  std::vector<std::string> inputs, outputs; ///< port names
  std::vector<Term> terms;
  int latencyCycles = 0;
  Number errorBound, coeffError;
  /// Terms whose implemented coefficient is not zero.
  int implementedTerms() const;
  static DesignResult read(const Json& j);
};

/// verify/verify.json.
struct VerifyRecord {
  bool passed = false;
  uint64_t vectors = 0, corners = 0;
  double errorBound = 0, maxObservedError = 0; ///< maxObservedError: corners and random vectors
  /// The targeted search for the worst input (sim/verify/worst_input.h): its worst error (at least
  /// maxObservedError), its evaluations and the input that has it.
  double searchedError = 0;
  uint64_t searchEvaluations = 0;
  std::string witness;
  std::string failure;
  /// The synthesised netlist on the same vectors (verify --netlist), when it was checked.
  struct Netlist {
    std::string target, cells;
    std::vector<std::string> unmodelled; ///< cells without a model: then not simulated
    bool simulated = false, passed = false;
    uint64_t vectors = 0;
    double seconds = 0;
  };
  std::optional<Netlist> netlist;
  /// Gappa on the design's <top>.g (sim/verify/certificate.h), when it ran.
  struct Certificate {
    bool proved = false;
    std::optional<bool> halvedRejected; ///< when the halved claim was run

    double gappaBound = 0, ratio = 0; ///< Gappa's own bound (worst output) over error_bound
  };
  std::optional<Certificate> certificate;
  /// The worst error verify found, by either.
  double worstError() const { return std::max(maxObservedError, searchedError); }
  static VerifyRecord read(const Json& j);
  /// What sim::verifyDesign found, as recorded.
  static VerifyRecord of(const sim::VerifyResult& r);
  Json json() const;
};

/// synth/synth.json (synth/synthesize.cpp writes it): the design's counts and the naive
/// baseline's.
struct SynthResult {
  struct Counts {
    int dsps = 0, luts = 0, ffs = 0, carries = 0;
    std::map<std::string, int> cells; ///< by cell type
    Number fmaxMhz;                   ///< median over the placements; null when not placed
    /// Whether it fits the part (compiler/targets/fit.h); none where the target names a family,
    /// not a part (generic, xc7, ecp5).
    std::optional<bool> fits;
    bool placed = false;    ///< nextpnr placed it (a target that places, and it fits)
    Count placedLogicCells; ///< after placement, on a target that places
    Count dspAvailable;     ///< the device's DSP blocks, on a target that places
    std::string style;      ///< the baseline's: how it was written
    /// Placed logic cells; null where nothing was placed (the synthesised LUTs are `luts`).
    Count logicCells() const;
    int cellsOfType(const std::string& type) const;
  };
  Counts design, baseline;
  static SynthResult read(const Json& j);
};

/// An evaluation's summary (sim::summaryJson, sim::cosimJson): eval/teacher.json,
/// eval/student_float.json, cosim/fixed.json, cosim/cosim.json.
struct EpisodesResult {
  double mean = 0, std = 0, median = 0, min = 0, max = 0;
  Number successRate, settlingTimeMedian; ///< plants with a success rule (the DelFly)
  std::vector<double> returns;            ///< episode by episode
  bool rtlEqualsFixed = false;            ///< cosim.json only
  /// Hold quality over the last half of each episode (sim/hold.h), for plants with a HoldSpec.
  struct Hold {
    std::string signal, unit;
    double tolerancePeakToPeak = 0;
    std::vector<double> toleranceActionStep; ///< per action; 0: not judged
    double fraction = 0;                     ///< of episodes that hold
    int limitCycles = 0;
    Number medianPeakToPeak;
    std::vector<double> medianActionStep; ///< per action
  };
  std::optional<Hold> hold;
  static EpisodesResult read(const Json& j);
};

/// analyze/analysis.json (sim::loopAnalysisJson): the loop about the operating point.
struct LoopResult {
  /// One controller's loop where it rests.
  struct Loop {
    std::string rest; ///< "at the point", "th = 0.0647", or "" when it rests nowhere near
    bool restsAtPoint = false;
    std::vector<std::vector<double>> gain; ///< per action, per state
    double spectralRadius = 0;
    bool stable = false;
    struct Eigenvalue {
      double re = 0, im = 0;
    };
    std::vector<Eigenvalue> eigenvalues;
    Number gainMarginDown, gainMarginUp; ///< none: stable all the way (or not stable at 1)
    int delayMarginSteps = -1;
    bool delayMarginUnbounded = false;
    Number delayMarginMs;
    std::vector<Number> roundingBound; ///< per state (implemented only); none: unbounded
  };
  std::string plant, whyNone; ///< whyNone: the reason there is no analysis ("" when there is)
  std::string point;
  std::vector<std::string> states, stateUnits, actions;
  double controlPeriod = 0;
  int commandDelay = 0;
  std::optional<Loop> written, implemented, teacher;
  /// Linear stability over perturbed vehicles (sim::populationStability), when the recipe has
  /// a population: on the report seeds' vehicles, the fixed-point student and the baseline.
  struct Population {
    std::string seeds;
    double perturb = 0;
    int delaySteps = 0;
    double delayMs = 0;
    long vehicles = 0, unstable = 0;
    double worstRadius = 0;
    Count baselineUnstable;
    Number baselineWorstRadius;
  };
  std::optional<Population> population;
  static LoopResult read(const Json& j);
};

/// sweep/sweep.json: the winner's recipe at other SBQ ranges and port precisions.
struct SweepRecord {
  struct Point {
    Count terms;
    Number ret, success;
  };
  struct Range {
    std::string range;
    Point ptq, qat;
  };
  struct Bits {
    int fracBits = 0;
    Number ret, success;
  };
  std::string seeds, library;
  double threshold = 0;
  bool refined = false, winnerRefined = false;
  int refineEvaluations = 0;
  Number floatReturn, floatSuccess;
  int floatTerms = 0;
  std::vector<Range> sbqRanges;
  std::vector<Bits> portBits;
  static SweepRecord read(const Json& j);
  Json json() const;
};

/// scenarios/scenarios.json (pipeline/stage_scenarios.cpp writes it); no scenarios for most
/// plants.
struct ScenariosResult {
  /// One controller on one scenario; any field may be missing.
  struct Controller {
    Number successRate, settlingTimeMedian, rmsPitchErrorDeg, rmsAltitudeError, effortGammaDeg,
        effortDeltaF, mean;
    Count limitCycles; ///< episodes whose last half is a sustained oscillation (sim/hold.h)
  };
  struct Scenario {
    std::string name;
    bool rtlEqualsFixed = false;
    std::map<std::string, Controller> controllers; ///< teacher, float, fixed, rtl, baseline
  };
  struct Recovery {
    std::string scenario;
    uint64_t seed = 0;
    double theta0Deg = 0, q0 = 0, u0 = 0, w0 = 0;
    bool baselineSuccess = false;
  };
  struct StartBin {
    double lo = 0, hi = 0;
    int episodes = 0;
    Number student, baseline;
  };
  struct SuccessByStart {
    std::string task;
    std::vector<StartBin> theta0Deg, q0;
  };
  std::string seeds, baseline;
  std::vector<Scenario> scenarios;
  std::optional<Recovery> recovery;
  std::optional<SuccessByStart> successByStart;
  static ScenariosResult read(const Json& j);
};

/// thesis/thesis.json: the thesis's Tables 3, 5 and 6 by its method and the corrected one
/// (pipeline/stage_thesis.cpp writes it); `tables` false unless preset thesis.
struct ThesisResult {
  struct TeacherRow { ///< Table 3: an algorithm's pick
    std::string algo, run;
    Number mean, std, reportMean, reportStd;
  };
  struct FitRow { ///< Table 5, the thesis's method
    std::string library, optimizer, params;
    bool qat = false;
    Number mse, ptqMse;
    int nonzeros = 0, failed = 0, points = 0;
  };
  struct PickRow { ///< Table 5, the corrected method
    std::string library, optimizer, params, error;
    bool qat = false, ok = false;
    int terms = 0, multiplies = 0;
    Number quantizedMse, rankReturn;
  };
  struct LoopRow { ///< Table 6: a policy in closed loop
    std::string policy;
    Number mean, std, stateMse, stateMseStd, ptqMean, ptqStd;
  };
  struct Table3 {
    std::string trials, selectSeeds, reportSeeds, thesisTeacher, correctedTeacher;
    std::vector<TeacherRow> thesis, corrected;
  };
  struct Table5 {
    std::string quant, rankSeeds;
    std::vector<FitRow> thesis;
    std::vector<PickRow> corrected;
  };
  struct Table6 {
    std::string trials, reportSeeds;
    std::vector<LoopRow> thesis, corrected; ///< the teacher first, then each variant
  };
  bool tables = false;
  Table3 table3;
  Table5 table5;
  Table6 table6;
  static ThesisResult read(const Json& j);
};

/// DIR/<stage>/manifest.json's wall time of each finished stage, in the table's order.
using StageSeconds = std::vector<std::pair<std::string, double>>;

/// report/summary.json: DESIGN 1.1's keys and more, the report stage's own result.
struct RunSummary {
  std::string env, preset, target, reportSeeds;
  std::string teacherAlgo; ///< empty: not known (not written)
  double teacherMean = 0, teacherStd = 0, studentFloatMean = 0, studentFloatStd = 0,
         studentFixedMean = 0, studentRtlMean = 0, studentRtlStd = 0, rtlMinusTeacher = 0;
  bool rtlEqualsFixed = false;
  int terms = 0;
  std::string coefficients; ///< the quantiser ("sbq:-6:7")
  int dsp = 0, ffs = 0, luts = 0, latencyCycles = 0;
  Count dspAvailable, logicCells; ///< logicCells: placed, else null (then luts says the size)
  bool placed = false;
  std::optional<bool> fits; ///< none: the target names no part
  Number fmaxMhz, latencyUsAtFmax, controlPeriodS, errorBound;
  double maxObservedError = 0;
  uint64_t verifiedVectors = 0;
  struct Baseline {
    int dsp = 0, ffs = 0;
    Count logicCells;
    std::optional<bool> fits;
  };
  Baseline baseline;
  Number studentRtlSuccessRate, studentRtlSettlingTimeMedian; ///< plants with a success rule
  struct ScenarioRow {
    std::string name;
    Number rtlSuccessRate, rtlSettlingTimeMedian, baselineSuccessRate, baselineSettlingTimeMedian;
    Count rtlLimitCycles, baselineLimitCycles;
    bool rtlEqualsFixed = false;
  };
  struct Scenarios {
    std::string baseline;
    std::vector<ScenarioRow> rows;
  };
  std::optional<Scenarios> scenarios; ///< the acceptance scenarios, for a plant that has them
  struct Thesis {
    std::string thesisTeacher, correctedTeacher;
  };
  std::optional<Thesis> thesis; ///< preset thesis only
  /// The loop about the operating point (analyze), for a plant that has one.
  struct Loop {
    std::string point;
    double spectralRadius = 0, fixedSpectralRadius = 0;
    Number teacherSpectralRadius, gainMarginDown, gainMarginUp, delayMarginMs;
    int delayMarginSteps = -1;
    /// Of the perturbed vehicles (LoopResult::Population), those the student's and the
    /// baseline's linear loops do not hold; none without a population.
    Count populationVehicles, populationUnstable, baselinePopulationUnstable;
  };
  std::optional<Loop> loop;
  /// Hold quality (sim/hold.h) of the RTL student and of the teacher, for a plant with one.
  struct Hold {
    double fraction = 0;
    int limitCycles = 0;
    Number medianPeakToPeak;
    std::vector<double> medianActionStep;
  };
  std::optional<Hold> rtlHold, teacherHold;
  StageSeconds stageSeconds;
  double wallSeconds = 0; ///< the stages' own times, the report's excepted
  std::string verdict;
  Json json() const;
};

/// A stage file's JSON, or a clear error naming the file (E-run-cache: the run directory was
/// changed by hand or by an older shiftlaw).
Json readStageJson(const std::string& path);

/// The error for a stage file that does not read as its type: names the file and the key.
[[noreturn]] void badStageFile(const std::string& path, const std::exception& why);

/// Reads a stage file as its type, with a clear error naming the file and the key when a key
/// is missing or of the wrong type.
template <typename Result> Result readStageResult(const std::string& path) {
  Json j = readStageJson(path);
  try {
    return Result::read(j);
  } catch (const nlohmann::json::exception& e) {
    badStageFile(path, e);
  }
}

} // namespace shiftlaw::pipeline
