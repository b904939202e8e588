// The cache of `shiftlaw run`: every stage writes DIR/<stage>/ and in it a manifest that says
// what the stage was computed from (its options, the shiftlaw build, the content digest of
// each upstream stage's outputs) and what it wrote (each file's content hash).
//
// A stage is done when its manifest matches what it would be computed from now; then it is
// skipped. Anything else redoes it, and because each stage's key holds its upstream stages'
// output digests, a redone stage whose outputs changed invalidates everything after it.
//
// Writing is atomic at the level of the stage: the stage fills DIR/.work/<stage>/, the manifest
// is written last, and one rename makes the directory appear. An interrupted run (Ctrl-C,
// SIGKILL, a power cut) leaves at most a .work/ directory, which the next run throws away, so
// a stage that looks done is done. A manifest that does not parse, that was edited (its own
// hash no longer matches), or whose files changed since it was written is a user error: the
// directory was touched by hand, and the run stops rather than trust or silently erase it.
#pragma once

#include "support/hash.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::pipeline {

using Json = nlohmann::ordered_json;

/// What a stage is computed from.
struct StageKey {
  std::string stage;
  Json options;                              ///< the stage's own settings
  std::map<std::string, std::string> inputs; ///< upstream stage -> its outputs' digest
};

/// DIR/<stage>/manifest.json.
struct Manifest {
  StageKey key;
  std::string version;                        ///< buildIdentity() of the shiftlaw that wrote it
  std::map<std::string, std::string> outputs; ///< path relative to the stage dir -> content hash
  double seconds = 0;                         ///< wall time of the stage when it ran
  Json facts;                                 ///< the stage's headline results, for the display
  /// One hash over every output (path and content): what downstream stages depend on.
  std::string digest() const;
};

/// What a manifest records as the version: SHIFTLAW_VERSION and the content hash of the running
/// executable, so that a rebuilt shiftlaw whose code changed never trusts an older one's stages.
const std::string& buildIdentity();

class StageCache {
public:
  explicit StageCache(std::string runDir);

  const std::string& runDir() const { return runDir_; }
  /// DIR/<stage>.
  std::string stageDir(const std::string& stage) const;

  /// Removes what an interrupted run left (DIR/.work/).
  void clearLeftovers() const;

  /// The stage's manifest, checked: absent (std::nullopt) when DIR/<stage> does not exist. A
  /// directory without a manifest, a manifest that does not parse or was edited, or an output
  /// file that is missing or changed is a UserError (E-run-cache) that names the file and says
  /// how to recover (--force STAGE).
  std::optional<Manifest> load(const std::string& stage) const;

  /// The stage's manifest when it matches `key` and this build; nothing otherwise.
  std::optional<Manifest> reusable(const StageKey& key) const;

  /// Runs `body(workDir)` in DIR/.work/<stage>/ (fresh and empty), then writes the manifest
  /// (every regular file under workDir except in dot-directories, which hold tools' build
  /// caches) and swaps the directory in as DIR/<stage>. `body` returns the facts.
  Manifest run(const StageKey& key, const std::function<Json(const std::string&)>& body) const;

private:
  std::string runDir_;
};

/// The wall time DIR/<stage>/manifest.json records, without checking the stage's outputs (the
/// report's timing table); none when the stage has no manifest.
std::optional<double> recordedSeconds(const std::string& runDir, const std::string& stage);

/// Every regular file under `dir` (relative paths, sorted), dot-directories skipped.
std::vector<std::string> listOutputs(const std::string& dir);

} // namespace shiftlaw::pipeline
