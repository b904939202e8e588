// The scenarios stage: every controller of the run on every scenario of the recipe (the
// DelFly's acceptance table: task B and C, nominal and with perturbed vehicles, sensor noise and
// delay), over the report seeds. The controllers: the teacher, the student as written (float),
// bit-exact (fixed) and as Verilog in closed loop (rtl, checked against fixed on every step),
// and the baseline the plant is flown with today (the DelFly's flight PD).
//
// scenarios/scenarios.json: {"seeds", "scenarios": [{"name", "plant", "controllers":
//   {"teacher"|"float"|"fixed"|"rtl"|"baseline": summary}}], "success_by_start": {...}}, the
// summaries as eval's JSON without the episodes. A recipe without scenarios records
// {"scenarios": []}.
#include "compiler/driver/compile.h"
#include "pipeline/stages.h"
#include "sim/baselines.h"
#include "sim/episode.h"
#include "sim/rtl/cosim.h"
#include "sim/rtl/design_dir.h"
#include "support/atomic_file.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/policy.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

Json summary(sim::EnvId env, const std::vector<sim::EpisodeRecord>& episodes) {
  Json j = Json::parse(sim::summaryJson(sim::envName(env), "", episodes));
  j.erase("episodes");
  j.erase("mode");
  return j;
}

/// Success rate against the start's |theta0| and |q0| (equal-width bins over the task's box),
/// for the student (RTL) and the baseline: where each loses the vehicle.
Json successByStart(const sim::PlantSetup& plant, const std::vector<uint64_t>& seeds,
                    const std::vector<sim::EpisodeRecord>& student,
                    const std::vector<sim::EpisodeRecord>& baseline) {
  constexpr int kBins = 8;
  const bool aggressive = plant.delflyTask == sim::DelFly::Task::C;
  const double thetaMax = aggressive ? 80 : 30, qMax = aggressive ? 10 : 3;
  struct Bin {
    int n = 0, student = 0, baseline = 0;
  };
  std::vector<Bin> theta(kBins), q(kBins);
  sim::DelFly d;
  sim::configurePlant(d, plant);
  for (size_t i = 0; i < seeds.size(); ++i) {
    d.reset(seeds[i]);
    double th = std::fabs(d.s[sim::DelFly::Theta]) * 180 / 3.14159265358979323846,
           rate = std::fabs(d.s[sim::DelFly::Q]);
    for (auto [bins, v, max] : {std::tuple{&theta, th, thetaMax}, {&q, rate, qMax}}) {
      Bin& b = (*bins)[static_cast<size_t>(std::min(kBins - 1, static_cast<int>(v / max * kBins)))];
      ++b.n;
      b.student += student[i].metrics.at("success") > 0;
      b.baseline += baseline[i].metrics.at("success") > 0;
    }
  }
  auto table = [&](const std::vector<Bin>& bins, double max) {
    Json rows = Json::array();
    for (int k = 0; k < kBins; ++k) {
      const Bin& b = bins[static_cast<size_t>(k)];
      rows.push_back({{"lo", max * k / kBins},
                      {"hi", max * (k + 1) / kBins},
                      {"episodes", b.n},
                      {"student", b.n ? Json(static_cast<double>(b.student) / b.n) : Json()},
                      {"baseline", b.n ? Json(static_cast<double>(b.baseline) / b.n) : Json()}});
    }
    return rows;
  };
  return {{"task", sim::taskName(plant.delflyTask)},
          {"theta0_deg", table(theta, thetaMax)},
          {"q0", table(q, qMax)}};
}

/// The report's hard recovery: a start the RTL student recovers and the baseline does not (the
/// hardest such by |theta0|/80 deg + |q0|/10 rad/s), else the hardest the student recovers.
size_t hardRecovery(const sim::PlantSetup& plant, const std::vector<uint64_t>& seeds,
                    const std::vector<sim::EpisodeRecord>& student,
                    const std::vector<sim::EpisodeRecord>& baseline) {
  sim::DelFly d;
  sim::configurePlant(d, plant);
  size_t best = 0;
  double bestScore = -1;
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (student[i].metrics.at("success") == 0) continue;
    d.reset(seeds[i]);
    double hardness = std::fabs(d.s[sim::DelFly::Theta]) / (80 * 3.14159265358979323846 / 180) +
                      std::fabs(d.s[sim::DelFly::Q]) / 10;
    double score = hardness + (baseline[i].metrics.at("success") == 0 ? 10 : 0);
    if (score > bestScore) bestScore = score, best = i;
  }
  return best;
}

/// Two trajectory tables with the same columns as one.
std::string joinCsv(const std::string& a, const std::string& b) {
  size_t body = b.find('\n');
  return a + (body == std::string::npos ? "" : b.substr(body + 1));
}

} // namespace

Facts runScenarios(const StageContext& c) {
  const Recipe& r = c.recipe;
  Json doc;
  doc["seeds"] = r.reportSeeds.text();
  doc["scenarios"] = Json::array();
  Facts f;
  f["scenarios"] = r.scenarios.size();
  if (r.scenarios.empty()) {
    writeFileAtomic((fs::path(c.work) / "scenarios.json").string(), doc.dump(2) + "\n");
    return f;
  }
  std::vector<uint64_t> seeds = r.reportSeeds.seeds();
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  std::string dir = (fs::path(c.work) / "design").string();
  copyDesign(c.input("compile"), dir);
  sim::DesignFiles design = sim::readDesignDir(dir);
  auto lib = sim::RtlLibrary::load(dir);
  runtime::ExpandedLaw baselineLaw = exactLaw("baseline.law", r.baselineLaw, CompileOptions{});
  const double total = static_cast<double>(r.scenarios.size());
  int index = 0;
  for (const Recipe::Scenario& s : r.scenarios) {
    sim::PlantSetup plant = r.scenarioPlant(s);
    auto tick = [&](double part, const std::string& what) {
      if (c.progress) c.progress(index + part, total, s.name + ": " + what);
    };
    tick(0, "teacher");
    rl::EnvOptions eo;
    eo.plant = plant;
    std::vector<sim::EpisodeRecord> t = rl::evaluatePolicy(teacher, seeds, eo, c.threads);
    tick(0.2, "baseline");
    std::vector<sim::EpisodeRecord> base = sim::evaluateOn(
        r.env, plant,
        [&] {
          return std::make_unique<sim::FloatLaw>(sim::FloatLaw::fromLawImpl(baselineLaw, false));
        },
        seeds, c.threads);
    tick(0.3, "student in RTL, fixed point and float");
    sim::CosimOptions o;
    o.seeds = seeds;
    o.threads = c.threads;
    sim::CosimRun run = sim::withPlant(r.env, plant, [&](auto prototype) {
      return sim::cosimulate(prototype, lib, design.tape, design.law, o);
    });
    if (!run.failure.empty())
      throw CheckFailed(fmt::format("scenarios: {}: RTL != fixed point\n{}", s.name, run.failure));
    Json row;
    row["name"] = s.name;
    row["plant"] = plantJson(plant);
    row["rtl_equals_fixed"] = true;
    row["controllers"] = {{"teacher", summary(r.env, t)},
                          {"float", summary(r.env, run.flt)},
                          {"fixed", summary(r.env, run.fixed)},
                          {"rtl", summary(r.env, run.rtl)},
                          {"baseline", summary(r.env, base)}};
    doc["scenarios"].push_back(row);
    if (s.successByStart && r.env == sim::EnvId::DelFly) {
      doc["success_by_start"] = successByStart(plant, seeds, run.rtl, base);
      // One hard start, every controller, for the report's figure.
      size_t i = hardRecovery(plant, seeds, run.rtl, base);
      sim::CosimOptions one;
      one.seeds = {seeds[i]};
      one.trajectories = true;
      sim::DelFly d;
      sim::configurePlant(d, plant);
      sim::CosimRun traj = sim::cosimulate(d, lib, design.tape, design.law, one);
      sim::TrajectoryLog teacherLog, baselineLog;
      rl::PolicyController tc{&teacher};
      sim::runEpisode(d, tc, seeds[i], &teacherLog);
      sim::FloatLaw bl = sim::FloatLaw::fromLawImpl(baselineLaw, false);
      sim::runEpisode(d, bl, seeds[i], &baselineLog);
      std::string csv =
          joinCsv(sim::trajectoryCsv(r.env, {{"teacher", &teacherLog}, {"baseline", &baselineLog}}),
                  traj.csv);
      writeFileAtomic((fs::path(c.work) / "recovery.csv").string(), csv);
      d.reset(seeds[i]);
      doc["recovery"] = {{"scenario", s.name},
                         {"seed", seeds[i]},
                         {"theta0_deg", d.s[sim::DelFly::Theta] * 180 / 3.14159265358979323846},
                         {"q0", d.s[sim::DelFly::Q]},
                         {"u0", d.s[sim::DelFly::U]},
                         {"w0", d.s[sim::DelFly::W]},
                         {"baseline_success", base[i].metrics.at("success") > 0}};
    }
    ++index;
    tick(0, "done");
  }
  doc["baseline"] = r.baselineName;
  writeFileAtomic((fs::path(c.work) / "scenarios.json").string(), doc.dump(2) + "\n");
  for (const auto& row : doc["scenarios"])
    f[row["name"].get<std::string>()] = {
        {"rtl_success", row["controllers"]["rtl"].value("success_rate", 0.0)},
        {"baseline_success", row["controllers"]["baseline"].value("success_rate", 0.0)}};
  return f;
}

namespace {

Json scenariosOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["report_seeds"] = r.reportSeeds.text();
  j["baseline"] = r.baselineLaw;
  Json rows = Json::array();
  for (const auto& s : r.scenarios)
    rows.push_back({{"name", s.name}, {"plant", plantJson(r.scenarioPlant(s))}});
  j["scenarios"] = rows;
  return j;
}

std::string scenariosSummary(const Facts& f) {
  if (f.value("scenarios", 0) == 0) return "none for this plant";
  std::string text;
  for (const auto& [name, row] : f.items()) {
    if (name == "scenarios") continue;
    text +=
        fmt::format("{}{}: RTL {:.1f} % vs baseline {:.1f} %", text.empty() ? "" : "; ", name,
                    100 * row.value("rtl_success", 0.0), 100 * row.value("baseline_success", 0.0));
  }
  return text;
}

} // namespace

const StageSpec& scenariosStage() {
  static const StageSpec s{"scenarios",
                           {"train", "compile"},
                           "every controller on every scenario (RTL checked in the loop)",
                           scenariosOptions,
                           runScenarios,
                           scenariosSummary};
  return s;
}

} // namespace shiftlaw::pipeline
