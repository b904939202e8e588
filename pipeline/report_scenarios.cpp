// The report's scenario section (pipeline/stage_scenarios.cpp writes what it reads): one table
// with every controller on every scenario, and where the student and the baseline lose the
// vehicle as the start gets harder.
#include "pipeline/report.h"
#include "pipeline/report_format.h"

#include <fmt/format.h>

namespace shiftlaw::pipeline {

namespace {

void successByStart(Document& doc, const Json& s, const std::string& baseline) {
  for (auto [key, label, unit] :
       {std::tuple{"theta0_deg", "|theta0|", "deg"}, {"q0", "|q0|", "rad/s"}}) {
    Table t;
    t.header = {fmt::format("{} [{}]", label, unit), "episodes", "student (RTL)", baseline};
    t.numeric = {false, true, true, true};
    for (const auto& b : s[key])
      t.rows.push_back({fmt::format("{:g} .. {:g}", b["lo"].get<double>(), b["hi"].get<double>()),
                        fmt::format("{}", b["episodes"].get<int>()), percent(b["student"]),
                        percent(b["baseline"])});
    t.caption = fmt::format("Task {}: success rate against the start's {}, in equal bins.",
                            s["task"].get<std::string>(), label);
    doc.table(t);
  }
}

} // namespace

void scenariosSection(Document& doc, const Json& in,
                      const std::map<std::string, ReportFigure>& figures) {
  if (!in.contains("scenarios") || in["scenarios"].empty()) return;
  std::string baseline = in.value("baseline", "baseline");
  doc.heading(2, "Scenarios");
  doc.paragraph(fmt::format(
      "Every controller on the same seeded starts, vehicles and noise (seeds {}); "
      "docs/simulation.md defines the scenarios. Success: no fall, and the pitch within 2 deg "
      "over the last 0.5 s. The RTL student equals the fixed-point one on every step of every "
      "episode (checked in the loop).",
      in["seeds"].get<std::string>()));
  Table t;
  t.header = {"scenario",
              "controller",
              "success",
              "settling (median) [s]",
              "RMS pitch [deg]",
              "RMS altitude [m]",
              "mean |Gamma| [deg]",
              "mean |delta_f| [Hz]",
              "mean return"};
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = t.numeric[1] = false;
  const std::vector<std::pair<std::string, std::string>> names{{"teacher", "teacher"},
                                                               {"float", "student, float"},
                                                               {"fixed", "student, fixed"},
                                                               {"rtl", "student, RTL"},
                                                               {"baseline", baseline}};
  for (const auto& row : in["scenarios"]) {
    bool first = true;
    for (const auto& [key, label] : names) {
      const Json& c = row["controllers"][key];
      t.rows.push_back({first ? row["name"].get<std::string>() : "", label,
                        percent(c.value("success_rate", Json())),
                        fixedDigits(c.value("settling_time_median", Json()), 3),
                        fixedDigits(c.value("rms_pitch_error_deg_mean", Json()), 2),
                        fixedDigits(c.value("rms_altitude_error_mean", Json()), 3),
                        fixedDigits(c.value("effort_gamma_deg_mean", Json()), 2),
                        fixedDigits(c.value("effort_delta_f_mean", Json()), 2),
                        fixedDigits(c.value("mean", Json()), 3)});
      first = false;
    }
  }
  t.caption = "RMS errors and efforts are per-episode values averaged over the episodes; "
              "settling is the 5 % band of the initial pitch error (at least 0.5 deg).";
  doc.table(t);
  if (figures.count("recovery"))
    doc.image(figures.at("recovery").file, figures.at("recovery").caption);
  if (in.contains("success_by_start")) successByStart(doc, in["success_by_start"], baseline);
}

} // namespace shiftlaw::pipeline
