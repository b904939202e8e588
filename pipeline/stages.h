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
// Each file the later stages or the report read is a type in pipeline/stage_results.h, with its
// JSON in one place. A stage returns its headline facts (manifest.json "facts"), which the
// display prints.
#pragma once

#include "pipeline/recipe.h"
#include "support/progress.h"

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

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

using Json = nlohmann::ordered_json;
using Facts = nlohmann::ordered_json;

/// One stage of `shiftlaw run`, the way the pass registry has one row per pass. A new stage is
/// its spec beside its run function (the recipe's settings it reads, what it shows) and one
/// line in stageTable(); the cache, the display, --force, --until and the report's stage
/// table all read it from there.
struct StageSpec {
  std::string name;
  std::vector<std::string> upstream; ///< the stages whose outputs it reads
  std::string what;                  ///< the display's words while it runs
  /// The recipe's settings it reads, as JSON: its cache key's options, so that changing one
  /// redoes exactly the stages that read it and those after them.
  nlohmann::ordered_json (*options)(const Recipe&);
  Facts (*run)(const StageContext&);
  /// Its facts as one display line ("7 terms, return -145.6 on 2000..2199").
  std::string (*summary)(const Facts&);
};

/// Each stage's spec, defined beside its run function.
const StageSpec& trainStage();     ///< pipeline/stages_teacher.cpp
const StageSpec& rolloutStage();   ///< pipeline/stages_teacher.cpp
const StageSpec& distillStage();   ///< pipeline/stages_student.cpp
const StageSpec& compileStage();   ///< pipeline/stages_hardware.cpp
const StageSpec& verifyStage();    ///< pipeline/stages_hardware.cpp
const StageSpec& synthStage();     ///< pipeline/stages_hardware.cpp
const StageSpec& cosimStage();     ///< pipeline/stages_hardware.cpp
const StageSpec& evalStage();      ///< pipeline/stages_teacher.cpp
const StageSpec& analyzeStage();   ///< pipeline/stage_analyze.cpp
const StageSpec& scenariosStage(); ///< pipeline/stage_scenarios.cpp
const StageSpec& sweepStage();     ///< pipeline/stages_student.cpp
const StageSpec& thesisStage();    ///< pipeline/stage_thesis.cpp
const StageSpec& reportStage();    ///< pipeline/report.cpp

/// Every stage, in the order they run (pipeline/stage_table.cpp).
const std::vector<StageSpec>& stageTable();
/// The stage called `name` (an internal error otherwise: names come from the table).
const StageSpec& stageSpec(const std::string& name);
/// The stages' names, in order.
const std::vector<std::string>& stageNames();
/// stageSpec(stage).options(recipe) and stageSpec(stage).upstream.
nlohmann::ordered_json stageOptions(const Recipe& recipe, const std::string& stage);
const std::vector<std::string>& upstreamOf(const std::string& stage);
/// The stage's facts as one display line.
std::string factsLine(const std::string& stage, const Facts& facts);

/// What every stage's options begin with: the plant and its set-up, then, for a stage that
/// learns or ranks on them, the recipe's learning scenario and margin scenarios.
struct PlantReads {
  bool learning = false; ///< trains or fits on the learning scenario
  bool margins = false;  ///< ranks candidates on the margin scenarios too
};
nlohmann::ordered_json plantOptions(const Recipe& recipe, PlantReads reads = {});

/// A return for a display line: one decimal when it is large (-142.7), three significant digits
/// when it is small (-0.0426, which one decimal shows as -0.0).
std::string returnText(double v);

/// Copies the files of a design directory (not its tools' caches) into `to`.
void copyDesign(const std::string& from, const std::string& to);

} // namespace shiftlaw::pipeline
