// The error bound, proved by another tool: Gappa on the design's <top>.g (compiler/backend/
// gappa.cpp writes it; docs/fixed-point.md, "The Gappa certificate").
//
// Three runs of gappa: the claim as written (every output's |hardware - L_impl| <= its bound),
// the same claim with every bound halved (which must not be proved: a script that proves
// anything proves nothing), and the bound Gappa finds by itself (`in ?`), so that a claim it
// cannot prove still says how close Gappa comes. Gappa accepts the script's rewriting hints
// only after checking them, and warns "not trivially equal" when the datapath's exact mirror is
// not L_impl: that is a failure of the design, not of the proof.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct GappaCheck {
  std::string skipped; ///< why gappa did not run (no script, or gappa not installed)
  bool proved = false; ///< every output's bound as the compiler states it
  bool halvedRejected = false;
  /// Empty when the mirror is L_impl; else Gappa's words on the hint it could not check.
  std::string mirrorMismatch;
  std::vector<std::string> outputs;
  /// Per output: as stated, and what Gappa proves (the stated bound once it is proved).
  std::vector<double> compilerBounds, gappaBounds;
  double seconds = 0;
  bool ran() const { return skipped.empty(); }
  /// Gappa's own bound over the compiler's, the worst output.
  double worstRatio() const;
};

/// Runs the checks on `script` (a design's <top>.g) in `work`. A script that is not there, or a
/// machine without gappa, gives skipped (scripts/setup.sh installs gappa).
GappaCheck checkGappaCertificate(const std::filesystem::path& script,
                                 const std::filesystem::path& work);

} // namespace shiftlaw::sim
