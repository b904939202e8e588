// The report's scenario section (pipeline/stage_scenarios.cpp writes what it reads): one table
// with every controller on every scenario, and where the student and the baseline lose the
// vehicle as the start gets harder.
#include "pipeline/report.h"
#include "pipeline/report_format.h"

#include <fmt/format.h>

namespace shiftlaw::pipeline {

namespace {

void successByStart(Document& doc, const ScenariosResult::SuccessByStart& s,
                    const std::string& baseline) {
  for (auto [bins, label, unit] :
       {std::tuple{&s.theta0Deg, "|theta0|", "deg"}, {&s.q0, "|q0|", "rad/s"}}) {
    Table t;
    t.header = {fmt::format("{} [{}]", label, unit), "episodes", "student (RTL)", baseline};
    t.numeric = {false, true, true, true};
    for (const ScenariosResult::StartBin& b : *bins)
      t.rows.push_back({fmt::format("{:g} .. {:g}", b.lo, b.hi), fmt::format("{}", b.episodes),
                        percent(b.student), percent(b.baseline)});
    t.caption =
        fmt::format("Task {}: success rate against the start's {}, in equal bins.", s.task, label);
    doc.table(t);
  }
}

} // namespace

void scenariosSection(Document& doc, const ScenariosResult& in,
                      const std::map<std::string, ReportFigure>& figures) {
  if (in.scenarios.empty()) return;
  const std::string& baseline = in.baseline;
  doc.heading(2, "Scenarios");
  doc.paragraph(fmt::format(
      "Every controller on the same seeded starts, vehicles and noise (seeds {}); "
      "docs/simulation.md defines the scenarios. Success: no fall, and the pitch within 2 deg "
      "over the last 0.5 s. The RTL student equals the fixed-point one on every step of every "
      "episode (checked in the loop).",
      in.seeds));
  Table t;
  t.header = {"scenario",
              "controller",
              "success",
              "settling (median) [s]",
              "RMS pitch [deg]",
              "RMS altitude [m]",
              "mean |Gamma| [deg]",
              "mean |delta_f| [Hz]",
              "limit cycles",
              "mean return"};
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = t.numeric[1] = false;
  const std::vector<std::pair<std::string, std::string>> names{{"teacher", "teacher"},
                                                               {"float", "student, float"},
                                                               {"fixed", "student, fixed"},
                                                               {"rtl", "student, RTL"},
                                                               {"baseline", baseline}};
  for (const ScenariosResult::Scenario& row : in.scenarios) {
    bool first = true;
    for (const auto& [key, label] : names) {
      auto found = row.controllers.find(key);
      ScenariosResult::Controller c =
          found == row.controllers.end() ? ScenariosResult::Controller{} : found->second;
      t.rows.push_back({first ? row.name : "", label, percent(c.successRate),
                        fixedDigits(c.settlingTimeMedian, 3), fixedDigits(c.rmsPitchErrorDeg, 2),
                        fixedDigits(c.rmsAltitudeError, 3), fixedDigits(c.effortGammaDeg, 2),
                        fixedDigits(c.effortDeltaF, 2),
                        c.limitCycles ? std::to_string(*c.limitCycles) : "-",
                        fixedDigits(c.mean, 3)});
      first = false;
    }
  }
  t.caption = "RMS errors and efforts are per-episode values averaged over the episodes; "
              "settling is the 5 % band of the initial pitch error (at least 0.5 deg), over the "
              "episodes that succeed; a limit "
              "cycle is an episode whose last half is a sustained pitch oscillation "
              "(docs/analysis.md, \"Hold quality\").";
  doc.table(t);
  if (figures.count("recovery"))
    doc.image(figures.at("recovery").file, figures.at("recovery").caption);
  if (in.successByStart) successByStart(doc, *in.successByStart, baseline);
}

} // namespace shiftlaw::pipeline
