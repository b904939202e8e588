// The report stage's data: what it reads from the stages, summary.json, the verdict, and the
// stage itself (pipeline/report.h).
#include "pipeline/report.h"

#include "compiler/law/coefficients.h"
#include "pipeline/stage_cache.h"
#include "pipeline/stages.h"
#include "sim/plant_setup.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

Json readJson(const fs::path& path) {
  return Json::parse(readFile(path));
}

/// The trajectory CSVs of eval (teacher) and cosim (rtl, float) as one table: same columns.
std::string joinCsv(const std::string& a, const std::string& b) {
  size_t body = b.find('\n');
  return a + (body == std::string::npos ? "" : b.substr(body + 1));
}

/// Placed logic cells (iCE40), else synthesised LUTs; null for a design that was not placed
/// on a target that places.
Json logicCells(const Json& synth) {
  if (synth.contains("utilization") && synth["utilization"].contains("ICESTORM_LC"))
    return synth["utilization"]["ICESTORM_LC"]["used"];
  if (synth.contains("fits") && !synth["fits"].get<bool>()) return Json();
  return synth.value("luts", 0);
}

} // namespace

ReportInputs loadReportInputs(const Recipe& recipe, const std::string& runDir) {
  ReportInputs in;
  in.recipe = recipe;
  in.runDir = runDir;
  fs::path d(runDir);
  in.train = readJson(d / "train" / "results.json");
  in.candidates = readJson(d / "distill" / "candidates.json");
  in.design = readJson(d / "compile" / "report.json");
  in.verify = readJson(d / "verify" / "verify.json");
  in.synth = readJson(d / "synth" / "synth.json");
  in.cosim = readJson(d / "cosim" / "cosim.json");
  in.fixed = readJson(d / "cosim" / "fixed.json");
  in.teacher = readJson(d / "eval" / "teacher.json");
  in.studentFloat = readJson(d / "eval" / "student_float.json");
  in.sweep = readJson(d / "sweep" / "sweep.json");
  in.thesis = readJson(d / "thesis" / "thesis.json");
  in.scenarios = readJson(d / "scenarios" / "scenarios.json");
  in.law = readFile(d / "distill" / "student.law");
  in.trajectoryCsv = joinCsv(readFile(d / "eval" / "teacher_trajectory.csv"),
                             readFile(d / "cosim" / "trajectory.csv"));
  for (const char* side : {"inputs", "outputs"})
    for (const auto& p : in.design[side])
      in.ports.push_back(p["name"].get<std::string>());
  in.controlPeriod = sim::withPlant(recipe.env, recipe.plant,
                                    [](auto plant) { return sim::controlPeriod(plant); });
  in.stageSeconds = Json::object();
  for (const std::string& stage : stageNames()) {
    if (stage == "report") continue; // still running
    fs::path m = d / stage / "manifest.json";
    if (fs::exists(m)) in.stageSeconds[stage] = readJson(m).value("seconds", 0.0);
  }
  return in;
}

std::string signedDigitForm(double value) {
  if (value == 0) return "0";
  mpq_class q(value); // a dyadic double converts exactly
  std::string out;
  for (const SignedDigit& digit : csdDigits(q)) {
    std::string power = fmt::format("2^{}", digit.exponent);
    if (out.empty())
      out = (digit.sign < 0 ? "-" : "") + power;
    else
      out += (digit.sign < 0 ? " - " : " + ") + power;
  }
  return out;
}

Json buildSummary(const ReportInputs& in) {
  const Recipe& r = in.recipe;
  Json s;
  s["env"] = sim::envName(r.env);
  s["preset"] = r.preset;
  s["target"] = r.target;
  s["report_seeds"] = r.reportSeeds.text();
  // Paths are relative to the directory of summary.json.
  s["teacher"] = "train/best";
  s["law"] = "distill/student.law";
  s["rtl"] = "compile";
  for (const auto& run : in.train["runs"])
    if (run["name"] == in.train["teacher"]) s["teacher_algo"] = run["algo"];
  s["teacher_mean"] = in.teacher["mean"];
  s["teacher_std"] = in.teacher["std"];
  s["student_float_mean"] = in.studentFloat["mean"];
  s["student_float_std"] = in.studentFloat["std"];
  s["student_fixed_mean"] = in.fixed["mean"];
  s["student_rtl_mean"] = in.cosim["mean"];
  s["student_rtl_std"] = in.cosim["std"];
  s["rtl_equals_fixed"] = in.cosim["rtl_equals_fixed"];
  s["rtl_minus_teacher"] = in.cosim["mean"].get<double>() - in.teacher["mean"].get<double>();
  int terms = 0;
  for (const auto& t : in.design["terms"])
    terms += t["implemented"].get<double>() != 0;
  s["terms"] = terms;
  s["coefficients"] = r.quant;
  s["dsp"] = in.synth["dsps"];
  s["dsp_available"] = in.synth.contains("utilization")
                           ? in.synth["utilization"]["ICESTORM_DSP"]["available"]
                           : Json();
  s["logic_cells"] = logicCells(in.synth);
  s["ffs"] = in.synth["ffs"];
  double fmax = in.synth.value("fmax_mhz", 0.0);
  s["fmax_mhz"] = fmax > 0 ? Json(fmax) : Json();
  int latency = in.design["latency_cycles"].get<int>();
  s["latency_cycles"] = latency;
  s["latency_us_at_fmax"] = fmax > 0 ? Json(latency / fmax) : Json();
  s["control_period_s"] = in.controlPeriod > 0 ? Json(in.controlPeriod) : Json();
  s["error_bound"] = in.design["error_bound"];
  s["max_observed_error"] = in.verify["max_observed_error"];
  s["verified_vectors"] = in.verify["vectors"];
  const Json& base = in.synth["baseline"];
  s["baseline"] = {{"dsp", base["dsps"]},
                   {"logic_cells", logicCells(base)},
                   {"ffs", base["ffs"]},
                   {"fits", base.value("fits", true)}};
  for (const char* metric : {"success_rate", "settling_time_median"})
    if (in.cosim.contains(metric)) s[std::string("student_rtl_") + metric] = in.cosim[metric];
  // The acceptance scenarios (the DelFly's): each one's success for the RTL student and the
  // baseline law, the numbers the verdict quotes.
  if (!in.scenarios.value("scenarios", Json::array()).empty()) {
    Json rows = Json::array();
    for (const auto& sc : in.scenarios["scenarios"]) {
      const Json& rtl = sc["controllers"]["rtl"];
      const Json& base = sc["controllers"]["baseline"];
      rows.push_back({{"name", sc["name"]},
                      {"rtl_success_rate", rtl["success_rate"]},
                      {"rtl_settling_time_median", rtl["settling_time_median"]},
                      {"baseline_success_rate", base["success_rate"]},
                      {"baseline_settling_time_median", base["settling_time_median"]},
                      {"rtl_equals_fixed", sc["rtl_equals_fixed"]}});
    }
    s["scenarios"] = {{"baseline", in.scenarios.value("baseline", "")}, {"rows", rows}};
  }
  if (in.thesis.value("tables", false))
    s["thesis"] = {{"tables", "thesis/thesis.json"},
                   {"thesis_teacher", in.thesis["table3"]["thesis_teacher"]},
                   {"corrected_teacher", in.thesis["table3"]["corrected_teacher"]}};
  double wall = 0;
  for (const auto& [stage, seconds] : in.stageSeconds.items())
    wall += seconds.get<double>();
  s["stage_seconds"] = in.stageSeconds;
  s["wall_seconds"] = wall; // the stages' own times, the report's excepted (it is still running)
  return s;
}

std::string verdictText(const Json& s) {
  std::string algo = s.value("teacher_algo", "");
  std::transform(algo.begin(), algo.end(), algo.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  std::string run = fmt::format("{} ({} preset, {})", s["env"].get<std::string>(),
                                s["preset"].get<std::string>(), s["target"].get<std::string>());
  std::string fmax = s["fmax_mhz"].is_null()
                         ? "no Fmax (not placed)"
                         : fmt::format("Fmax {:.1f} MHz", s["fmax_mhz"].get<double>());
  std::string dsp = s["dsp_available"].is_null() ? fmt::format("{} DSPs", s["dsp"].get<int>())
                                                 : fmt::format("{} of {} DSPs", s["dsp"].get<int>(),
                                                               s["dsp_available"].get<int>());
  // What every verdict ends with: the hardware.
  std::string hardware =
      fmt::format("on {}, {:.0f} logic cells, {}, {} cycles of latency.", dsp,
                  s["logic_cells"].is_null() ? 0.0 : s["logic_cells"].get<double>(), fmax,
                  s["latency_cycles"].get<int>());
  if (s.contains("scenarios")) {
    // A success-rate task (the DelFly): its returns are tiny and say little; quote the success
    // on each acceptance scenario against the baseline's.
    std::string rows, baseline = s["scenarios"]["baseline"].get<std::string>();
    bool exact = s["rtl_equals_fixed"].get<bool>();
    for (const auto& row : s["scenarios"]["rows"]) {
      rows +=
          fmt::format("{}{:.1f} % of {} ({} {:.1f} %)", rows.empty() ? "" : ", ",
                      100 * row["rtl_success_rate"].get<double>(), row["name"].get<std::string>(),
                      baseline, 100 * row["baseline_success_rate"].get<double>());
      exact = exact && row["rtl_equals_fixed"].get<bool>();
    }
    return fmt::format("{}: the {}-term {} student of the {} teacher, as RTL, succeeds in {} over "
                       "seeds {}; the RTL equals the fixed-point model {}, {}",
                       run, s["terms"].get<int>(), s["coefficients"].get<std::string>(), algo, rows,
                       s["report_seeds"].get<std::string>(),
                       exact ? "on every step" : "NOT on every step", hardware);
  }
  return fmt::format(
      "{}: the {} teacher scores {:.1f} over seeds {}; its {}-term {} student scores {:.1f} in "
      "floating point and {:.1f} as RTL ({:+.1f} against the teacher; the RTL returns equal the "
      "fixed-point model's {}), {}",
      run, algo, s["teacher_mean"].get<double>(), s["report_seeds"].get<std::string>(),
      s["terms"].get<int>(), s["coefficients"].get<std::string>(),
      s["student_float_mean"].get<double>(), s["student_rtl_mean"].get<double>(),
      s["rtl_minus_teacher"].get<double>(),
      s["rtl_equals_fixed"].get<bool>() ? "exactly" : "NOT exactly", hardware);
}

Facts runReport(const StageContext& c) {
  ReportInputs in = loadReportInputs(c.recipe, c.runDir);
  fs::path figures = fs::path(c.work) / "figures";
  fs::create_directories(figures);
  std::map<std::string, ReportFigure> figs = renderReportFigures(in, figures.string());
  Json summary = buildSummary(in);
  summary["verdict"] = verdictText(summary);
  Document doc = buildReport(in, summary, figs);
  writeFileAtomic((fs::path(c.work) / "summary.json").string(), summary.dump(2) + "\n");
  writeFileAtomic((fs::path(c.work) / "report.md").string(), renderMarkdown(doc));
  // Image paths are relative to DIR (where report.md is published), and the work directory
  // is DIR/.work/report: its parent holds "report/figures/..." under the same relative path.
  writeFileAtomic((fs::path(c.work) / "report.html").string(),
                  renderHtml(doc, fs::path(c.work).parent_path().string()));
  Facts f;
  f["figures"] = figs.size();
  f["verdict"] = summary["verdict"];
  return f;
}

namespace {

Json reportOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["preset"] = r.preset;
  j["target"] = r.target;
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string reportSummary(const Facts& f) {
  return fmt::format("{} figures", f.value("figures", 0));
}

} // namespace

const StageSpec& reportStage() {
  static const StageSpec s{"report",
                           {"train", "distill", "compile", "verify", "synth", "cosim", "eval",
                            "scenarios", "sweep", "thesis"},
                           "writing the report",
                           reportOptions,
                           runReport,
                           reportSummary};
  return s;
}

} // namespace shiftlaw::pipeline
