#include "sim/verify/certificate.h"

#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <regex>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

/// One claim of the goal: |value - L_port| <= m 2^e.
const std::regex kClaim(R"(\|([A-Za-z0-9_]+) - L_([A-Za-z0-9_]+)\| <= (-?[0-9]+)b(-?[0-9]+))");

/// A threshold of 0: Gappa refines its intervals until nothing improves (its default stops at
/// 1 %, short of bounds the compiler meets to the last few ulps).
constexpr const char* kThreshold = "-Echange-threshold=0";

/// m 2^e, as the scripts state bounds and Gappa prints them.
struct Dyadic {
  uint64_t mantissa = 0;
  int exponent = 0;
};

std::optional<Dyadic> parseDyadic(const std::string& mantissa, const std::string& exponent) {
  try {
    if (mantissa.starts_with('-')) return std::nullopt; // an upper end of |...| is not negative
    return Dyadic{std::stoull(mantissa), exponent.empty() ? 0 : std::stoi(exponent)};
  } catch (const std::out_of_range&) {
    return std::nullopt;
  }
}

/// a <= b, exactly.
bool atMost(Dyadic a, Dyadic b) {
  if (a.mantissa == 0) return true;
  if (b.mantissa == 0) return false;
  auto bits = [](uint64_t m) { return 64 - std::countl_zero(m); };
  int shift = a.exponent - b.exponent;
  if (shift >= 0) {
    if (bits(a.mantissa) + shift > 64) return false; // a >= 2^64 2^b.e > b
    return (static_cast<unsigned __int128>(a.mantissa) << shift) <= b.mantissa;
  }
  if (bits(b.mantissa) - shift > 64) return true;
  return a.mantissa <= (static_cast<unsigned __int128>(b.mantissa) << -shift);
}

double value(Dyadic d) {
  return std::ldexp(static_cast<double>(d.mantissa), d.exponent);
}

struct GappaRun {
  int status = 0;
  std::string output;
};

/// gappa on `script`. Gappa is deterministic, so a run is cached by its version and the text
/// (the product holds the exit status on its first line, then gappa's output).
GappaRun cachedGappa(const std::string& version, const std::string& script) {
  std::string key = fmt::format("gappa\x01{}\x01{}\x01{}", version, kThreshold, script);
  fs::path product =
      cachedBuild(sharedCacheRoot() / "gappa", key, "gappa.log", [&](const BuildSite& site) {
        fs::path file = site.dir / "script.g", log = site.dir / "gappa.raw";
        { std::ofstream(file, std::ios::binary) << script; }
        fs::remove(log);
        int status = runCommand({"gappa", kThreshold, file.string()}, log.string());
        if (status < 0)
          userError(nullptr, {}, "E-tool", fmt::format("gappa did not run (see {})", log.string()));
        std::ofstream(site.output, std::ios::binary) << status << '\n' << readFile(log);
      });
  std::string text = readFile(product);
  size_t eol = text.find('\n');
  return {std::stoi(text.substr(0, eol)), text.substr(eol + 1)};
}

/// Gappa's words on a hint it could not check (the mirror is not L_impl), or empty.
std::string mirrorMismatch(const std::string& output) {
  auto at = output.find("not trivially equal");
  if (at == std::string::npos) return "";
  auto from = output.rfind("Warning:", at);
  if (from == std::string::npos) from = at;
  return output.substr(from, output.find('\n', output.find('\n', at) + 1) - from);
}

} // namespace

double GappaCheck::worstRatio() const {
  double worst = 0;
  for (size_t k = 0; k < gappaBounds.size() && k < compilerBounds.size(); ++k)
    if (compilerBounds[k] > 0) worst = std::max(worst, gappaBounds[k] / compilerBounds[k]);
  return worst;
}

GappaCheck checkGappaCertificate(const fs::path& script, const fs::path& work,
                                 const GappaOptions& options) {
  GappaCheck c;
  if (!fs::exists(script)) {
    c.skipped = "the design has no Gappa script";
    return c;
  }
  fs::create_directories(work);
  fs::path versionLog = work / "version.log";
  fs::remove(versionLog);
  if (runCommand({"gappa", "--version"}, versionLog.string()) != 0) {
    c.skipped = "gappa is not installed (scripts/setup.sh installs it)";
    return c;
  }
  std::string version = readFile(versionLog);
  auto start = std::chrono::steady_clock::now();
  std::string text = readFile(script);
  // The claim's outputs and bounds, and the two variants asked: `in ?`, and bounds halved.
  std::vector<Dyadic> stated;
  std::string open, halved;
  auto last = text.cbegin();
  for (std::sregex_iterator it(text.begin(), text.end(), kClaim), end; it != end; ++it) {
    const std::smatch& m = *it;
    std::optional<Dyadic> bound = parseDyadic(m[3].str(), m[4].str());
    if (!bound) continue;
    c.outputs.push_back(m[2].str());
    stated.push_back(*bound);
    c.compilerBounds.push_back(value(*bound));
    std::string head(last, m[0].first);
    std::string lhs = fmt::format("|{} - L_{}|", m[1].str(), m[2].str());
    open += head + lhs + " in ?";
    halved += head + fmt::format("{} <= {}b{}", lhs, bound->mantissa, bound->exponent - 1);
    last = m[0].second;
  }
  open.append(last, text.cend());
  halved.append(last, text.cend());
  if (c.outputs.empty()) {
    c.skipped = fmt::format("{} states no claim shiftlaw can read", script.string());
    return c;
  }
  std::future<GappaRun> half;
  if (options.halved)
    half = std::async(std::launch::async, [&] { return cachedGappa(version, halved); });
  GappaRun asked = cachedGappa(version, open);
  c.mirrorMismatch = mirrorMismatch(asked.output);
  if (half.valid()) {
    GappaRun h = half.get();
    c.halvedRejected = h.status != 0;
    if (c.mirrorMismatch.empty()) c.mirrorMismatch = mirrorMismatch(h.output);
  }
  // Each output's enclosure: "|value - L_port| in [lo, m b e {decimal, 2^(...)}]".
  c.proved = c.mirrorMismatch.empty();
  for (size_t k = 0; k < c.outputs.size(); ++k) {
    std::regex result(fmt::format(
        R"(\|[A-Za-z0-9_]+ - L_{}\| in \[[^,]*, ([0-9]+)(?:b(-?[0-9]+))?)", c.outputs[k]));
    std::smatch m;
    std::optional<Dyadic> upper;
    if (std::regex_search(asked.output, m, result)) upper = parseDyadic(m[1].str(), m[2].str());
    c.gappaBounds.push_back(upper ? value(*upper) : INFINITY);
    c.proved = c.proved && upper && atMost(*upper, stated[k]);
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

} // namespace shiftlaw::sim
