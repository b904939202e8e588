#include "sim/native_model.h"

#include "sim/controllers.h"
#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {
std::mutex nativeMutex;
} // namespace

std::shared_ptr<NativeLibrary> NativeLibrary::load(const std::string& dirName) {
  std::lock_guard<std::mutex> lock(nativeMutex);
  fs::path dir(dirName);
  std::string top = nlohmann::json::parse(readFile(dir / "report.json")).at("top");
  std::string source = readFile(dir / (top + ".c")), header = readFile(dir / (top + ".h"));
  fs::path so = cachedBuild(
      dir / ".native", source + "\x01" + header, "model.so", [&](const BuildSite& site) {
        std::ofstream(site.dir / (top + ".c")) << source;
        std::ofstream(site.dir / (top + ".h")) << header;
        std::string log = (site.dir / "build.log").string();
        if (runCommand({"cc", "-std=c99", "-O2", "-shared", "-fPIC", "-o", site.output.string(),
                        (site.dir / (top + ".c")).string()},
                       log) != 0)
          userError(nullptr, {}, "E-build",
                    fmt::format("cannot compile the C model of '{}' (see {})", dirName, log));
      });
  auto lib = std::shared_ptr<NativeLibrary>(new NativeLibrary);
  lib->object_ = SharedObject::open(so);
  lib->eval_ = lib->object_->function<EvalFn>((top + "_eval").c_str());
  return lib;
}

NativeLaw::NativeLaw(std::shared_ptr<NativeLibrary> lib, runtime::Tape tape)
    : lib_(std::move(lib)), tape_(std::move(tape)), in_(tape_.inputs.size()),
      out_(tape_.outputs.size()) {}

void NativeLaw::act(const float* obs, double* action) {
  for (size_t i = 0; i < in_.size(); ++i)
    in_[i] = quantizeInput(obs[i], tape_.inputs[i]);
  lib_->eval()(in_.data(), out_.data());
  for (size_t k = 0; k < out_.size(); ++k)
    action[k] = dequantizeOutput(out_[k], tape_.outputs[k]);
}

} // namespace shiftlaw::sim
