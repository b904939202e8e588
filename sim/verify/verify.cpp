#include "sim/verify/verify.h"

#include "sim/rtl/design_dir.h"

#include "compiler/targets/targets.h"
#include "runtime/tape.h"
#include "sim/rtl/netlist.h"
#include "sim/rtl/verilator_build.h"
#include "sim/rtl/verilator_harness.h"
#include "sim/verify/exact_reference.h"
#include "sim/verify/worst_input.h"
#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <ostream>
#include <random>
#include <unistd.h>
#include <variant>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

/// An integer range per input: a sub-box where the compiler's bound is largest.
using CodeBox = std::vector<std::pair<int64_t, int64_t>>;

/// The worst sub-boxes of the compiler's subdivision (report.json error_bound_boxes), as input
/// codes; none from a design compiled without them. Only a hint for where to draw vectors, so
/// an entry of another shape (a hand-edited report) is passed over.
std::vector<CodeBox> worstBoxes(const nlohmann::json& report, const runtime::Tape& t) {
  std::vector<CodeBox> boxes;
  const nlohmann::json none = nlohmann::json::array();
  const nlohmann::json& listed =
      report.contains("error_bound_boxes") && report["error_bound_boxes"].is_array()
          ? report["error_bound_boxes"]
          : none;
  for (const auto& b : listed) {
    CodeBox box;
    for (const auto& p : t.inputs) {
      double lo = static_cast<double>(p.qlo), hi = static_cast<double>(p.qhi);
      if (b.is_object() && b.contains("inputs") && b["inputs"].is_object() &&
          b["inputs"].contains(p.name)) {
        const auto& r = b["inputs"][p.name];
        if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number()) break;
        lo = std::max(lo, std::ceil(std::ldexp(r[0].get<double>(), p.frac)));
        hi = std::min(hi, std::floor(std::ldexp(r[1].get<double>(), p.frac)));
      }
      if (!(lo <= hi)) break; // also NaN
      box.push_back({static_cast<int64_t>(lo), static_cast<int64_t>(hi)});
    }
    if (box.size() == t.inputs.size()) boxes.push_back(std::move(box));
  }
  return boxes;
}

/// Corners of the box (all of them up to 2^12, else the first 4096 in Gray order), then
/// random integers: half uniform over each input's representable range, half (when the
/// compiler named them) uniform within the sub-boxes where its bound is largest, in turn.
std::vector<int64_t> makeVectors(const runtime::Tape& t, uint64_t random, uint64_t seed,
                                 const std::vector<CodeBox>& boxes, uint64_t& corners) {
  size_t n = t.inputs.size();
  std::vector<int64_t> v;
  uint64_t numCorners = n >= 12 ? 4096 : (uint64_t(1) << n);
  for (uint64_t c = 0; c < numCorners; ++c) {
    uint64_t gray = c ^ (c >> 1);
    for (size_t i = 0; i < n; ++i)
      v.push_back((gray >> (i % 64)) & 1 ? t.inputs[i].qhi : t.inputs[i].qlo);
  }
  corners = numCorners;
  std::mt19937_64 rng(seed);
  for (uint64_t k = 0; k < random; ++k) {
    const CodeBox* box = boxes.empty() || k % 2 == 0 ? nullptr : &boxes[(k / 2) % boxes.size()];
    for (size_t i = 0; i < n; ++i) {
      std::uniform_int_distribution<int64_t> d(box ? (*box)[i].first : t.inputs[i].qlo,
                                               box ? (*box)[i].second : t.inputs[i].qhi);
      v.push_back(d(rng));
    }
  }
  return v;
}

std::string describeVector(const runtime::Tape& t, const int64_t* x) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < t.inputs.size(); ++i) {
    const runtime::PortFormat& p = t.inputs[i];
    // A code beyond the declared range is a test of the input's saturation: say where it lands.
    auto lo = static_cast<int64_t>(std::ceil(std::ldexp(p.lo, p.frac)));
    auto hi = static_cast<int64_t>(std::floor(std::ldexp(p.hi, p.frac)));
    int64_t held = lo <= hi ? std::clamp(x[i], lo, hi) : x[i];
    std::string saturated =
        held == x[i]
            ? std::string()
            : fmt::format(", saturated to {:.9g}", std::ldexp(static_cast<double>(held), -p.frac));
    parts.push_back(fmt::format("{}={} ({:.9g}{})", p.name, x[i],
                                std::ldexp(static_cast<double>(x[i]), -p.frac), saturated));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

/// Builds (or reuses) the verilated harness of `verilog` (the RTL, or a netlist in its place)
/// beside the design's C model, under DIR/.verify: the executable, or why it did not build (a
/// failed check, exit 1, with the log that says why; so is a Verilator runtime that does not
/// build).
std::variant<fs::path, std::string> buildHarness(const DesignFiles& design,
                                                 const std::string& verilog, bool netlist,
                                                 std::ostream* progress) {
  const std::string& top = design.top;
  std::string cSource = readFile(design.dir / (top + ".c"));
  std::string cHeader = readFile(design.dir / (top + ".h"));
  std::vector<HarnessFile> harness = harnessFiles(design, HarnessFrontEnd::Verify);
  // A netlist is yosys's output: lint on it would only list yosys's unused wires.
  std::vector<std::string> lint = netlist ? std::vector<std::string>{"-Wno-lint", "-Wno-style"}
                                          : std::vector<std::string>{"-Wall"};
  struct BuildFailed {
    std::string message;
  };
  try {
    return cachedBuild(
        design.dir / ".verify",
        verilog + "\x01" + cSource + "\x01" + cHeader + harnessKey(harness) + lint.front(),
        "harness", [&](const BuildSite& site) {
          const fs::path& build = site.dir;
          std::string log = (build / "build.log").string();
          writeHarness(build, harness);
          std::ofstream(build / (top + ".v"), std::ios::binary) << verilog;
          std::ofstream(build / (top + ".c"), std::ios::binary) << cSource;
          std::ofstream(build / (top + ".h"), std::ios::binary) << cHeader;
          if (progress)
            *progress << fmt::format("verify: building the {} harness (verilator, cc)\n",
                                     netlist ? "netlist's" : "RTL's");
          if (runCommand({SHIFTLAW_CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic",
                          "-Werror", "-c", (build / (top + ".c")).string(), "-o",
                          (build / "model.o").string()},
                         log) != 0)
            throw BuildFailed{
                fmt::format("the C model does not compile as strict C99 (see {})", log)};
          HarnessBuild b;
          b.sources = {build / (top + ".v")};
          b.top = top;
          b.buildDir = build;
          b.log = log;
          b.lintFlags = lint;
          b.harnessSource = build / harness.back().name;
          b.includeDirs = {build.string()};
          b.extra = {(build / "model.o").string()};
          b.output = site.output;
          if (!buildHarnessBinary(b))
            throw BuildFailed{fmt::format("verilator failed to build the {} harness (see {})",
                                          netlist ? "netlist's" : "RTL's", log)};
        });
  } catch (const BuildFailed& f) {
    return f.message;
  } catch (const UserError& e) {
    if (e.code() != "E-build") throw; // a cache that cannot be written is the user's to fix
    return std::string(e.what());
  }
}

/// Runs vectors through a harness: the Verilog's outputs then the C model's, or why not.
std::variant<std::string, std::string> runHarness(const fs::path& exe,
                                                  const std::vector<int64_t>& vectors, size_t ni,
                                                  size_t no, const std::string& what) {
  uint64_t n = ni ? vectors.size() / ni : 0;
  fs::path build = exe.parent_path();
  fs::path vecFile = build / fmt::format("vectors-{}.bin", ::getpid());
  fs::path outFile = build / fmt::format("results-{}.bin", ::getpid());
  {
    std::ofstream f(vecFile, std::ios::binary);
    f.write(reinterpret_cast<const char*>(&n), 8);
    f.write(reinterpret_cast<const char*>(vectors.data()),
            static_cast<std::streamsize>(vectors.size() * 8));
  }
  std::string runLog = (build / fmt::format("run-{}.log", ::getpid())).string();
  fs::remove(runLog);
  int rc = runCommand({exe.string(), vecFile.string(), outFile.string()}, runLog);
  std::string runText = fs::exists(runLog) ? readFile(runLog) : "";
  fs::remove(vecFile);
  fs::remove(runLog);
  if (rc != 0) {
    fs::remove(outFile);
    return std::variant<std::string, std::string>(
        std::in_place_index<1>, fmt::format("{} simulation failed: {}", what, runText));
  }
  std::string raw = readFile(outFile);
  fs::remove(outFile);
  if (raw.size() != n * 2 * no * 8)
    return std::variant<std::string, std::string>(
        std::in_place_index<1>,
        fmt::format("{} simulation produced a truncated result file", what));
  return std::variant<std::string, std::string>(std::in_place_index<0>, std::move(raw));
}

} // namespace

VerifyResult verifyDesign(const std::string& dirName, const VerifyOptions& o) {
  DesignFiles design = readDesignDir(dirName);
  nlohmann::json report = design.report;
  runtime::Tape tape = design.tape;
  std::unique_ptr<ExactReference> exact;
  try {
    std::vector<int> fracs;
    for (const auto& p : tape.inputs)
      fracs.push_back(p.frac);
    exact = std::make_unique<ExactReference>(design.law, fracs);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    userError(nullptr, {}, "E-io",
              fmt::format("'{}' holds a malformed design: {}", dirName, e.what()));
  }
  VerifyResult result;
  result.errorBound = report.at("error_bound").get<double>();
  size_t ni = tape.inputs.size(), no = tape.outputs.size();

  // Checks each vector's outputs (`what`'s, then C's): `what` == interpreter == C, and the error
  // within the bound. Returns the errors, or nothing with `failure` set.
  auto check = [&](const std::vector<int64_t>& vectors, const std::string& raw, const char* what,
                   std::string& failure) -> std::optional<std::vector<double>> {
    uint64_t n = ni ? vectors.size() / ni : 0;
    const int64_t* outs = reinterpret_cast<const int64_t*>(raw.data());
    std::vector<int64_t> scratch(tape.numSlots), model(no);
    std::vector<double> errors(n, 0);
    for (uint64_t i = 0; i < n; ++i) {
      const int64_t* x = &vectors[i * ni];
      tape.run(x, model.data(), scratch.data());
      for (size_t k = 0; k < no; ++k) {
        int64_t rtl = outs[i * no + k], c = outs[(n + i) * no + k];
        if (rtl != model[k] || c != model[k]) {
          failure =
              fmt::format("vector {}: {}\n  output {}: {} {}, interpreter {}, C {}", i,
                          describeVector(tape, x), tape.outputs[k].name, what, rtl, model[k], c);
          return std::nullopt;
        }
        double err = exact->error(k, x, model[k], tape.outputs[k].frac);
        errors[i] = std::max(errors[i], err);
        if (err > result.errorBound) {
          failure = fmt::format(
              "vector {}: {}\n  output {} = {} ({:.9g}) is {:.6g} from clip(L_impl(x)), beyond "
              "the error bound {:.6g}",
              i, describeVector(tape, x), tape.outputs[k].name, model[k],
              std::ldexp(static_cast<double>(model[k]), -tape.outputs[k].frac), err,
              result.errorBound);
          return std::nullopt;
        }
      }
    }
    return errors;
  };
  // Builds a harness and runs and checks the vectors through it.
  auto simulateAndCheck = [&](const std::string& verilog, bool netlist,
                              const std::vector<int64_t>& vectors,
                              std::string& failure) -> std::optional<std::vector<double>> {
    const char* what = netlist ? "netlist" : "RTL";
    std::variant<fs::path, std::string> exe = buildHarness(design, verilog, netlist, o.log);
    if (auto* f = std::get_if<std::string>(&exe)) {
      failure = *f;
      return std::nullopt;
    }
    std::variant<std::string, std::string> raw =
        runHarness(std::get<fs::path>(exe), vectors, ni, no, what);
    if (raw.index() == 1) {
      failure = std::get<1>(raw);
      return std::nullopt;
    }
    return check(vectors, std::get<0>(raw), what, failure);
  };

  std::string rtl = readFile(design.dir / (design.top + ".v"));

  // The netlist's synthesis and model, and gappa, need only the design: they start now and run
  // beside the RTL's check (yosys and the RTL harness's compile overlap on two cores).
  struct PreparedNetlist {
    NetlistCheck check;
    SimulationNetlist net;
    std::variant<fs::path, std::string> exe;
    double seconds = 0;
  };
  std::future<PreparedNetlist> netlistJob;
  if (o.netlist) {
    const TargetCaps& target =
        targetCaps(o.netlistTarget.empty() ? report.value("target", "generic") : o.netlistTarget);
    if (o.log && o.netlistFile.empty())
      *o.log << fmt::format("verify: synthesising the netlist ({})\n", target.yosysSynth);
    netlistJob = std::async(std::launch::async, [&design, &rtl, &o, &target] {
      PreparedNetlist p;
      auto start = std::chrono::steady_clock::now();
      if (o.netlistFile.empty()) {
        p.net = synthesiseForSimulation(rtl, design.top, target, design.dir / ".verify");
        p.check.source = target.yosysSynth;
      } else {
        fs::path work = design.dir / ".verify" / fmt::format("netlist-file-{}", ::getpid());
        p.net = modelNetlist(readFile(o.netlistFile), design.top, target, work);
        fs::remove_all(work);
        p.check.source = o.netlistFile;
      }
      p.check.target = target.name;
      p.check.cells = p.net.describeCells();
      for (const auto& [type, n] : p.net.unmodelled)
        p.check.unmodelled.push_back(type);
      if (p.net.simulatable()) p.exe = buildHarness(design, p.net.verilog, true, nullptr);
      p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return p;
    });
  }
  std::future<GappaCheck> gappaJob;
  if (o.certificate) {
    if (o.log) *o.log << "verify: proving the bound with gappa\n";
    gappaJob = std::async(std::launch::async, [&design, &o] {
      return checkGappaCertificate(design.dir / (design.top + ".g"),
                                   design.dir / ".verify" / "gappa",
                                   {.halved = o.certificateHalved});
    });
  }

  std::vector<int64_t> vectors =
      makeVectors(tape, o.vectors, o.seed, worstBoxes(report, tape), result.corners);
  std::optional<std::vector<double>> errors = simulateAndCheck(rtl, false, vectors, result.failure);
  if (!errors) return result;
  result.vectorsChecked = errors->size();
  for (double e : *errors)
    result.maxObservedError = std::max(result.maxObservedError, e);

  if (o.search > 0 && ni > 0 && !errors->empty()) {
    // Start from the 16 worst vectors seen, most promising first.
    std::vector<size_t> order(errors->size());
    for (size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    size_t starts = std::min<size_t>(16, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(starts), order.end(),
                      [&](size_t a, size_t b) { return (*errors)[a] > (*errors)[b]; });
    std::vector<std::vector<int64_t>> from;
    // The corners first: polynomial gains peak there, so that is where floors that line up
    // hurt most. makeVectors put them at the front.
    for (uint64_t c = 0; c < std::min<uint64_t>(result.corners, 64); ++c)
      from.emplace_back(vectors.begin() + static_cast<long>(c * ni),
                        vectors.begin() + static_cast<long>((c + 1) * ni));
    for (size_t s = 0; s < starts; ++s)
      from.emplace_back(vectors.begin() + static_cast<long>(order[s] * ni),
                        vectors.begin() + static_cast<long>((order[s] + 1) * ni));
    if (o.log) *o.log << "verify: searching for the worst input\n";
    WorstInput w = searchWorstInput(tape, *exact, from, o.search);
    result.searchEvaluations = w.evaluations;
    // The witness through the RTL and C as well: the search ran on the interpreter.
    std::optional<std::vector<double>> werr = simulateAndCheck(rtl, false, w.input, result.failure);
    if (!werr) return result;
    result.searchedError = (*werr)[0];
    result.witness = fmt::format("{} (output {})", describeVector(tape, w.input.data()),
                                 tape.outputs[w.output].name);
    vectors.insert(vectors.end(), w.input.begin(), w.input.end()); // the netlist's too
  }

  if (o.netlist) {
    // The same vectors (and the search's witness) through the synthesised netlist.
    PreparedNetlist p = netlistJob.get();
    NetlistCheck& nc = result.netlist.emplace(std::move(p.check));
    auto start = std::chrono::steady_clock::now();
    if (p.net.simulatable()) {
      nc.simulated = true;
      if (auto* f = std::get_if<std::string>(&p.exe)) {
        nc.failure = *f;
      } else {
        std::variant<std::string, std::string> raw =
            runHarness(std::get<fs::path>(p.exe), vectors, ni, no, "netlist");
        std::optional<std::vector<double>> nerr;
        if (raw.index() == 1)
          nc.failure = std::get<1>(raw);
        else
          nerr = check(vectors, std::get<0>(raw), "netlist", nc.failure);
        nc.passed = nerr.has_value();
        if (nerr) nc.vectors = nerr->size();
      }
    }
    nc.seconds =
        p.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (nc.simulated && !nc.passed) {
      result.failure = "the netlist: " + nc.failure;
      return result;
    }
  }
  if (o.certificate) {
    result.certificate = gappaJob.get();
    const GappaCheck& g = *result.certificate;
    if (!g.mirrorMismatch.empty()) {
      result.failure = fmt::format("gappa: the datapath's exact mirror in {}.g is not L_impl:\n{}",
                                   design.top, g.mirrorMismatch);
      return result;
    }
  }
  result.passed = true;
  return result;
}

} // namespace shiftlaw::sim
