// `shiftlaw run` as a library: the stages of pipeline/recipe.h in order, each skipped when its
// cached result matches (pipeline/stage_cache.h), with a line of progress per stage, and the
// verdict at the end. docs/tutorial.md walks through it.
#pragma once

#include "pipeline/recipe.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace shiftlaw::pipeline {

struct RunOptions {
  Recipe recipe;
  std::string out = "out/run";    ///< DIR
  std::vector<std::string> force; ///< stage names, or "all": redo them whatever the cache says
  std::string until;              ///< stop after this stage (empty: run them all)
  unsigned threads = 1;
  std::ostream* display = nullptr; ///< progress lines and the verdict (stdout)
  bool terminal = false;           ///< redraw progress lines in place
};

struct RunResult {
  int status = 0;      ///< 0 done, 1 a check failed
  std::string verdict; ///< the closing paragraph
  std::vector<std::string> ran, cached;
  double seconds = 0; ///< this invocation's wall time
};

/// Runs the pipeline. Throws UserError for bad input (exit status 2); a failed check is a
/// result with status 1 (its stage is not marked done).
RunResult runPipeline(const RunOptions& options);

/// Checks the stage names of --force and --until; a UserError listing the stages otherwise.
void checkStageName(const std::string& name, const std::string& flag, bool allowAll);

} // namespace shiftlaw::pipeline
