// The stages of `shiftlaw run`, each a call of the libraries the other commands use, writing its
// results into its own (work) directory. The files each stage writes are the interface between
// them and the report, listed here once:
//   train/    rl::runExperiment's DIR: results.json, best/ (the teacher), runs/, curves.csv/png
//   rollout/  rollout.csv (the distiller's data)
//   distill/  student.law (the winner), candidates.json, candidates.md
//   compile/  the design directory of student.law for the target (compile's output)
//   verify/   design/ (a copy, verified), verify.json
//   synth/    design/ (a copy, synthesised), synth.json
//   cosim/    design/ (a copy, verilated), cosim.json, fixed.json, trajectory.csv
//   eval/     teacher.json, student_float.json, teacher_trajectory.csv
//   scenarios/ scenarios.json: every controller on every scenario of the recipe (the DelFly's)
//   sweep/    sweep.json: closed-loop return against the SBQ range (PTQ, QAT) and port bits
//   thesis/   thesis.json: Tables 3, 5, 6 both ways (preset thesis; else only "tables": false),
//             laws/<variant>.law (each variant's corrected pick)
// A stage returns its headline facts (manifest.json "facts"), which the display prints.
#pragma once

#include "pipeline/recipe.h"
#include "support/progress.h"

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <stdexcept>
#include <string>

namespace shiftlaw::pipeline {

/// A check that failed (verify or co-simulation mismatch, no student): exit status 1.
class CheckFailed : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct StageContext {
  const Recipe& recipe;
  std::string runDir; ///< DIR: the finished stages are DIR/<stage>/
  std::string work;   ///< this stage's directory while it runs
  ProgressCallback progress;
  std::ostream& log; ///< the libraries' own messages (kept in DIR/<stage>/log.txt)
  unsigned threads = 1;
  /// DIR/<stage>/<file> of a finished stage.
  std::string input(const std::string& stage, const std::string& file = "") const;
};

using Facts = nlohmann::ordered_json;

Facts runTrain(const StageContext& c);
Facts runRollout(const StageContext& c);
Facts runDistill(const StageContext& c);
Facts runCompile(const StageContext& c);
Facts runVerify(const StageContext& c);
Facts runSynth(const StageContext& c);
Facts runCosim(const StageContext& c);
Facts runEval(const StageContext& c);
Facts runScenarios(const StageContext& c); ///< pipeline/stage_scenarios.cpp
Facts runSweep(const StageContext& c);
Facts runThesis(const StageContext& c); ///< pipeline/stage_thesis.cpp
Facts runReport(const StageContext& c); ///< pipeline/report.cpp

/// Copies the files of a design directory (not its tools' caches) into `to`.
void copyDesign(const std::string& from, const std::string& to);

/// The stage's facts as one display line ("7 terms, return -145.6 on 2000..2199").
std::string factsLine(const std::string& stage, const Facts& facts);

} // namespace shiftlaw::pipeline
