#include "sim/rtl/verilator_build.h"

#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

namespace shiftlaw::sim {

namespace fs = std::filesystem;
using namespace std::string_literals;

namespace {

/// The compiler of the runtime and the harness. Verilator's makefile compiles the model with
/// its configured CXX (g++ on Debian); both follow the Itanium C++ ABI with libstdc++, and
/// the runtime's cache key holds this compiler's identity.
constexpr const char* kCxx = "c++";

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `c++ --version`, once per process: a compiler upgrade must not reuse objects it did not make.
const std::string& compilerIdentity() {
  static const std::string id = [] {
    fs::path log = fs::temp_directory_path() / fmt::format("shiftlaw-cxx-{}.log", ::getpid());
    fs::remove(log);
    int rc = runCommand({kCxx, "--version"}, log.string());
    std::string text = rc == 0 ? readAll(log) : "";
    fs::remove(log);
    if (text.empty())
      userError(nullptr, {}, "E-build",
                fmt::format("'{} --version' failed: a C++ compiler is needed to build verilated "
                            "models (scripts/setup.sh installs one)",
                            kCxx));
    return text;
  }();
  return id;
}

/// Verilator's defines for a model without SystemC or coverage (verilated.mk's
/// VK_CPPFLAGS_ALWAYS), so that the runtime and the model agree on every configuration macro.
std::vector<std::string> verilatorDefines(bool trace) {
  std::string t = trace ? "1" : "0";
  return {"-DVM_COVERAGE=0",     "-DVM_SC=0",     "-DVM_TRACE=" + t,     "-DVM_TRACE_FST=0",
          "-DVM_TRACE_VCD=" + t, "-faligned-new", "-fcf-protection=none"};
}

std::vector<std::string> runtimeSources(bool trace) {
  std::vector<std::string> s = {"verilated.cpp", "verilated_threads.cpp"};
  if (trace) s.push_back("verilated_vcd_c.cpp");
  return s;
}

} // namespace

std::string verilatorInclude() {
  const char* root = std::getenv("VERILATOR_ROOT");
  return (root && *root ? std::string(root) : std::string(SHIFTLAW_VERILATOR_ROOT)) + "/include";
}

fs::path verilatorRuntime(bool trace) {
  std::string include = verilatorInclude();
  std::vector<std::string> flags = {"-std=gnu++17", "-O2", "-fPIC", "-w"};
  for (const auto& d : verilatorDefines(trace))
    flags.push_back(d);
  // The key: the runtime's sources as they are (a Verilator upgrade changes them), the flags
  // and the compiler.
  std::string key = "verilator-runtime\x01" + compilerIdentity();
  for (const auto& f : flags)
    key += f + '\x01';
  for (const auto& src : runtimeSources(trace))
    key += src + '\x01' + readAll(fs::path(include) / src) + '\x01';
  return cachedBuild(
      sharedCacheRoot() / "verilator-runtime", key, "libverilated.a", [&](const BuildSite& site) {
        std::string log = (site.dir / "build.log").string();
        std::vector<std::string> ar = {"ar", "rcs", site.output.string()};
        for (const auto& src : runtimeSources(trace)) {
          fs::path obj = site.dir / (fs::path(src).stem().string() + ".o");
          std::vector<std::string> cc = {kCxx};
          cc.insert(cc.end(), flags.begin(), flags.end());
          for (const std::string& a : {"-I" + include, "-I" + include + "/vltstd", "-c"s,
                                       include + "/" + src, "-o"s, obj.string()})
            cc.push_back(a);
          if (runCommand(cc, log) != 0)
            userError(nullptr, {}, "E-build",
                      fmt::format("Verilator's runtime ({}) does not compile "
                                  "(see {})",
                                  src, log));
          ar.push_back(obj.string());
        }
        if (runCommand(ar, log) != 0)
          userError(nullptr, {}, "E-build",
                    fmt::format("cannot archive Verilator's runtime (see {})", log));
      });
}

namespace {

/// Verilator's C++ for `sources`, in buildDir/obj (nothing compiled yet).
std::optional<VerilatedModel> verilateOnly(const std::vector<fs::path>& sources,
                                           const std::string& top, const fs::path& buildDir,
                                           const std::string& log, bool trace,
                                           const std::vector<std::string>& lintFlags) {
  VerilatedModel m{buildDir / "obj" / ("V" + top + "__ALL.a"), buildDir / "obj"};
  // A large model (a netlist flattened through its cell models: 1.4 MB of Verilog for the thesis
  // law) is split into files the make below compiles side by side: 11.7 s became 6.5 s on 2
  // cores. A design's own RTL stays one file.
  std::vector<std::string> vl = {"verilator",  "--cc",           "-O3",
                                 "-Wno-fatal", "--output-split", "5000"};
  vl.insert(vl.end(), lintFlags.begin(), lintFlags.end());
  for (const auto& a : {"--top-module", top.c_str()})
    vl.push_back(a);
  vl.push_back("-Mdir");
  vl.push_back(m.objDir.string());
  vl.push_back("-CFLAGS");
  vl.push_back("-fPIC");
  if (trace) vl.push_back("--trace");
  for (const auto& s : sources)
    vl.push_back(s.string());
  if (runCommand(vl, log) != 0) return std::nullopt;
  return m;
}

/// The model's own archive (the runtime comes from verilatorRuntime()). The code that runs once
/// (constructors, initial values) is compiled without optimisation.
bool compileModel(const VerilatedModel& m, const std::string& top, const std::string& log) {
  unsigned jobs = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
  return runCommand({"make", "-s", "-j" + std::to_string(jobs), "-C", m.objDir.string(), "-f",
                     "V" + top + ".mk", m.archive.filename().string(), "OPT_FAST=-O2",
                     "OPT_SLOW=-O0"},
                    log) == 0 &&
         fs::exists(m.archive);
}

/// c++ with Verilator's defines and include paths: what the harness's compile and its link share.
std::vector<std::string> harnessCompiler(const VerilatedModel& model, bool trace,
                                         const std::vector<std::string>& includeDirs) {
  std::string include = verilatorInclude();
  std::vector<std::string> cc = {kCxx, "-std=gnu++17", "-O2", "-fPIC"};
  for (const auto& d : verilatorDefines(trace))
    cc.push_back(d);
  for (const auto& d : includeDirs)
    cc.push_back("-I" + d);
  for (const auto& d : {model.objDir.string(), include, include + "/vltstd"})
    cc.push_back("-I" + d);
  return cc;
}

} // namespace

bool buildHarnessBinary(const HarnessBuild& b) {
  std::optional<VerilatedModel> model =
      verilateOnly(b.sources, b.top, b.buildDir, b.log, b.trace, b.lintFlags);
  if (!model) return false;
  auto modelBuilt =
      std::async(std::launch::async, [&] { return compileModel(*model, b.top, b.log); });
  fs::path object = b.buildDir / "harness_main.o";
  std::vector<std::string> compile = harnessCompiler(*model, b.trace, b.includeDirs);
  for (const auto& arg :
       {std::string("-c"), b.harnessSource.string(), std::string("-o"), object.string()})
    compile.push_back(arg);
  bool harnessBuilt = runCommand(compile, b.log) == 0;
  if (!modelBuilt.get() || !harnessBuilt) return false;
  // The link: the harness's object, the extras, the model's archive, the runtime.
  std::vector<std::string> link = harnessCompiler(*model, b.trace, {});
  link.push_back(object.string());
  link.insert(link.end(), b.extra.begin(), b.extra.end());
  for (const auto& arg :
       {model->archive.string(), verilatorRuntime(b.trace).string(), std::string("-pthread"),
        std::string("-latomic"), std::string("-o"), b.output.string()})
    link.push_back(arg);
  return runCommand(link, b.log) == 0;
}

} // namespace shiftlaw::sim
