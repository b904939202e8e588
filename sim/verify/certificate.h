// The error bound, proved by another tool: Gappa on the design's <top>.g (compiler/backend/
// gappa.cpp writes it; docs/fixed-point.md, "The Gappa certificate").
//
// One run of gappa decides the claim: each output's goal `|hardware - L_impl| <= bound` is
// asked as `in ?`, and Gappa's answer is an enclosure it has proved; the claim holds when every
// enclosure's upper end is at most the stated bound (compared exactly, as dyadics). A goal Gappa
// is handed takes it longer to give up on (12 s against 3.8 s on a 27-term law) and reached
// nothing the open question did not on any example. Asked for, a second run states every bound
// halved, which must not be proved: a script that proves anything proves nothing. Gappa accepts
// the script's rewriting hints only after checking them, and warns "not trivially equal" when
// the datapath's exact mirror is not L_impl: that is a failure of the design, not of the proof.
// Runs are cached by gappa's version and the script's text (sharedCacheRoot()/gappa).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct GappaCheck {
  std::string skipped; ///< why gappa did not run (no script, or gappa not installed)
  bool proved = false; ///< every output's bound as the compiler states it
  /// With GappaOptions::halved: whether the claim with every bound halved was refused.
  std::optional<bool> halvedRejected;
  /// Empty when the mirror is L_impl; else Gappa's words on the hint it could not check.
  std::string mirrorMismatch;
  std::vector<std::string> outputs;
  /// Per output: as stated, and the enclosure's upper end Gappa proves (INFINITY: none).
  std::vector<double> compilerBounds, gappaBounds;
  double seconds = 0;
  bool ran() const { return skipped.empty(); }
  /// Gappa's own bound over the compiler's, the worst output.
  double worstRatio() const;
};

struct GappaOptions {
  bool halved = false; ///< also run the claim with every bound halved (tests and reviews)
};

/// Runs the checks on `script` (a design's <top>.g) in `work`. A script that is not there, or a
/// machine without gappa, gives skipped (scripts/setup.sh installs gappa).
GappaCheck checkGappaCertificate(const std::filesystem::path& script,
                                 const std::filesystem::path& work,
                                 const GappaOptions& options = {});

} // namespace shiftlaw::sim
