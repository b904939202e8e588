#include "sim/verify/certificate.h"

#include "support/diagnostics.h"
#include "support/subprocess.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

/// One claim of the goal: |value - L_port| <= m 2^e.
const std::regex kClaim(R"(\|([A-Za-z0-9_]+) - L_([A-Za-z0-9_]+)\| <= (-?[0-9]+)b(-?[0-9]+))");

struct GappaRun {
  int status = 0;
  std::string output;
};

GappaRun runGappa(const std::string& script, const fs::path& work, const std::string& tag) {
  fs::path file = work / (tag + ".g"), log = work / (tag + ".log");
  { std::ofstream(file, std::ios::binary) << script; }
  // A threshold of 0: Gappa refines its intervals until nothing improves (its default stops at
  // 1 %, short of bounds the compiler meets to the last few ulps).
  int rc = runCommand({"gappa", "-Echange-threshold=0", file.string()}, log.string());
  return {rc, readFile(log)};
}

} // namespace

double GappaCheck::worstRatio() const {
  double worst = 0;
  for (size_t k = 0; k < gappaBounds.size() && k < compilerBounds.size(); ++k)
    if (compilerBounds[k] > 0) worst = std::max(worst, gappaBounds[k] / compilerBounds[k]);
  return worst;
}

GappaCheck checkGappaCertificate(const fs::path& script, const fs::path& work) {
  GappaCheck c;
  if (!fs::exists(script)) {
    c.skipped = "the design has no Gappa script";
    return c;
  }
  fs::create_directories(work);
  if (runCommand({"gappa", "--version"}, (work / "version.log").string()) != 0) {
    c.skipped = "gappa is not installed (scripts/setup.sh installs it)";
    return c;
  }
  auto start = std::chrono::steady_clock::now();
  std::string text = readFile(script);
  // The claim's outputs and bounds, and the two variants: bounds halved, and `in ?`.
  std::string halved, open;
  auto last = text.cbegin();
  for (std::sregex_iterator it(text.begin(), text.end(), kClaim), end; it != end; ++it) {
    const std::smatch& m = *it;
    c.outputs.push_back(m[2].str());
    int64_t mantissa = std::stoll(m[3].str());
    int exponent = std::stoi(m[4].str());
    c.compilerBounds.push_back(std::ldexp(static_cast<double>(mantissa), exponent));
    std::string head(last, m[0].first);
    std::string lhs = fmt::format("|{} - L_{}|", m[1].str(), m[2].str());
    halved += head + fmt::format("{} <= {}b{}", lhs, mantissa, exponent - 1);
    open += head + lhs + " in ?";
    last = m[0].second;
  }
  halved.append(last, text.cend());
  open.append(last, text.cend());
  if (c.outputs.empty()) {
    c.skipped = fmt::format("{} states no claim shiftlaw can read", script.string());
    return c;
  }
  GappaRun claim = runGappa(text, work, "claim");
  GappaRun half = runGappa(halved, work, "halved");
  // Gappa's own bound only where it could not prove the compiler's (else that is its bound).
  GappaRun own = claim.status == 0 ? GappaRun{} : runGappa(open, work, "own");
  for (const GappaRun* r : {&claim, &half, &own}) {
    auto at = r->output.find("not trivially equal");
    if (at != std::string::npos && c.mirrorMismatch.empty()) {
      auto from = r->output.rfind("Warning:", at);
      c.mirrorMismatch = r->output.substr(from == std::string::npos ? at : from,
                                          r->output.find('\n', r->output.find('\n', at) + 1) -
                                              (from == std::string::npos ? at : from));
    }
  }
  c.proved = claim.status == 0 && c.mirrorMismatch.empty();
  c.halvedRejected = half.status != 0;
  // Gappa's own bounds: "|value - L_port| in [lo, m b e {decimal, 2^(...)}]".
  if (c.proved) c.gappaBounds = c.compilerBounds;
  for (size_t k = 0; !c.proved && k < c.outputs.size(); ++k) {
    const std::string& port = c.outputs[k];
    std::regex result(
        fmt::format(R"(\|[A-Za-z0-9_]+ - L_{}\| in \[[^,]*, [^{{]*\{{([^,]+),)", port));
    std::smatch m;
    c.gappaBounds.push_back(std::regex_search(own.output, m, result) ? std::stod(m[1].str())
                                                                     : INFINITY);
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

} // namespace shiftlaw::sim
