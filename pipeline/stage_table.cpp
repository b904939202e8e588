// The stages of `shiftlaw run` in the order they run: one line each. Each spec (its upstream
// stages, the settings it reads, its run function and display line) is defined beside the
// stage's run function.
#include "pipeline/stages.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

namespace shiftlaw::pipeline {

const std::vector<StageSpec>& stageTable() {
  static const std::vector<StageSpec> table = [] {
    std::vector<StageSpec> t{trainStage(),   rolloutStage(),   distillStage(), compileStage(),
                             verifyStage(),  synthStage(),     cosimStage(),   evalStage(),
                             analyzeStage(), scenariosStage(), sweepStage(),   thesisStage(),
                             reportStage()};
    // Upstream stages run first: the cache keys of later stages hold their outputs' digests.
    for (size_t i = 0; i < t.size(); ++i)
      for (const std::string& up : t[i].upstream) {
        bool earlier = false;
        for (size_t k = 0; k < i; ++k)
          earlier |= t[k].name == up;
        SHIFTLAW_ASSERT(earlier, "stage " + t[i].name + " reads " + up + ", which runs later");
      }
    return t;
  }();
  return table;
}

const StageSpec& stageSpec(const std::string& name) {
  for (const StageSpec& s : stageTable())
    if (s.name == name) return s;
  SHIFTLAW_ASSERT(false, "no stage '" + name + "'");
  return stageTable().front();
}

const std::vector<std::string>& stageNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const StageSpec& s : stageTable())
      n.push_back(s.name);
    return n;
  }();
  return names;
}

nlohmann::ordered_json stageOptions(const Recipe& recipe, const std::string& stage) {
  return stageSpec(stage).options(recipe);
}

const std::vector<std::string>& upstreamOf(const std::string& stage) {
  return stageSpec(stage).upstream;
}

std::string factsLine(const std::string& stage, const Facts& facts) {
  return stageSpec(stage).summary(facts);
}

nlohmann::ordered_json plantOptions(const Recipe& r, PlantReads reads) {
  nlohmann::ordered_json j;
  j["env"] = sim::envName(r.env);
  if (r.env == sim::EnvId::DelFly) j["plant"] = plantJson(r.plant);
  if (reads.learning && r.learningScenario) j["learning_plant"] = plantJson(r.learningPlant());
  if (reads.margins && !r.marginScenarios.empty()) {
    nlohmann::ordered_json margins = nlohmann::ordered_json::array();
    for (const sim::PlantSetup& p : r.marginPlants())
      margins.push_back(plantJson(p));
    j["margin_plants"] = margins;
  }
  return j;
}

std::string returnText(double v) {
  return std::abs(v) >= 10 ? fmt::format("{:.1f}", v) : fmt::format("{:.3g}", v);
}

} // namespace shiftlaw::pipeline
