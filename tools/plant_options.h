// Flags and loading shared by eval and cosim: plant options, and a law or design directory
// turned into the models the controllers need.
#pragma once

#include "compiler/driver/compile.h"
#include "runtime/tape.h"
#include "sim/episode.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"
#include "tools/options.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <string>

namespace shiftlaw::tools {

/// --task, --control-hz and the scenario as given; sim::plantSetup checks and applies them.
struct PlantFlags {
  std::string task = "B"; ///< DelFly task A, B or C
  double controlHz = 200; ///< DelFly control rate
  sim::ScenarioRequest scenario;
  CLI::Option *taskOption = nullptr, *controlHzOption = nullptr; ///< to tell given from default
  /// The set-up; --task or --control-hz for a plant other than the DelFly is an error (E-usage),
  /// as the scenario flags are (sim::plantSetup).
  sim::PlantSetup setup(sim::EnvId env) const;
};

/// The DelFly's flags (docs/simulation.md, "Scenarios"), for every command that runs a plant.
void addPlantFlags(CLI::App& app, PlantFlags& f);

/// The warning for a law whose input names are its own (they bind by position).
void warnPositional(sim::EnvId env, const std::vector<std::string>& names);

/// After closed-loop episodes: a warning when the law saw clamped observations often.
void warnIfClamped(const std::vector<sim::EpisodeRecord>& episodes);

/// A law's inputs take the observation by position (checked against the plant's observation
/// names: a permutation is an error, names of the law's own a warning), its outputs are the
/// action vector.
template <typename Plant> void checkShape(sim::EnvId env, const runtime::Tape& t) {
  if (t.outputs.size() > static_cast<size_t>(Plant::kAct) || t.outputs.empty())
    userError(nullptr, {}, "E-usage",
              fmt::format("the law has {} output{}; {} takes {} action(s)", t.outputs.size(),
                          t.outputs.size() == 1 ? "" : "s", Plant::kName, Plant::kAct));
  std::vector<std::string> names;
  for (const auto& p : t.inputs)
    names.push_back(p.name);
  if (sim::bindLawInputs(env, names) == sim::InputBinding::ByPosition) warnPositional(env, names);
}

struct LoadedDesign {
  std::string dir;                ///< a design directory (for rtl), possibly a temporary one
  runtime::Tape tape;             ///< the bit-exact model
  runtime::ExpandedLaw law;       ///< law_impl.json: L and L_impl, exact
  std::vector<double> errorBound; ///< the proven bound per output (report.json)
};

/// From a design directory (--rtl DIR) or by compiling a law (into a cache directory under the
/// system's temporary directory when a directory is needed: the RTL or the native C model).
LoadedDesign loadDesign(const std::string& law, const std::string& rtlDir,
                        const std::string& dialect, const std::string& inputs,
                        const std::string& outputs, bool needDirectory);

} // namespace shiftlaw::tools
