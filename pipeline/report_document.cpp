// The report's text: sections, tables and where the figures go (pipeline/report.h).
#include "pipeline/report.h"
#include "pipeline/report_format.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace shiftlaw::pipeline {

namespace {

/// The law's equations: the lines that assign an output, without comments.
std::string equations(const std::string& law) {
  std::istringstream in(law);
  std::string line, out;
  while (std::getline(in, line)) {
    std::string body = line.substr(0, line.find('#'));
    if (body.find('=') != std::string::npos && body.rfind("let", 0) != 0) out += body + "\n";
  }
  return out;
}

void controllers(Document& doc, const ReportInputs& in) {
  Table t;
  t.header = {"controller", "mean", "std", "median", "worst", "best"};
  bool delfly = in.cosim.contains("success_rate");
  if (delfly) t.header.insert(t.header.end(), {"success", "settling (median) [s]"});
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = false;
  auto row = [&](const std::string& name, const Json& j) {
    std::vector<Text> r{name,           cell(j["mean"]), cell(j["std"]), cell(j["median"]),
                        cell(j["min"]), cell(j["max"])};
    if (delfly) {
      r.push_back(j.contains("success_rate")
                      ? fmt::format("{:.1f} %", 100 * j["success_rate"].get<double>())
                      : "-");
      r.push_back(j.contains("settling_time_median") ? cell(j["settling_time_median"], 3) : "-");
    }
    t.rows.push_back(r);
  };
  row("teacher (" + in.train["teacher"].get<std::string>() + ", neural network)", in.teacher);
  row("student, floating point (the law as written)", in.studentFloat);
  row("student, fixed point (bit-exact model)", in.fixed);
  row("student, RTL (Verilator co-simulation)", in.cosim);
  t.caption = fmt::format("Return over reset seeds {} (one episode each). The RTL column is the "
                          "Verilog itself in the loop; its returns {} the fixed-point model's, "
                          "episode by episode.",
                          in.recipe.reportSeeds.text(),
                          in.cosim["rtl_equals_fixed"].get<bool>() ? "equal" : "DIFFER from");
  doc.table(t);
}

void lawSection(Document& doc, const ReportInputs& in) {
  doc.heading(2, "The student law");
  doc.paragraph(fmt::format("Distilled from the teacher's episodes by the candidate search "
                            "(below), with coefficients quantised to `{}` (sparse bit "
                            "quantisation: each a sum of at most two signed powers of two, so "
                            "every constant multiply is shifts and an add).",
                            in.recipe.quant));
  doc.code(equations(in.law));
  Table t;
  t.header = {"output", "term", "coefficient", "as signed powers of two", "shift-adds"};
  t.numeric = {false, false, true, false, true};
  for (const auto& term : in.design["terms"]) {
    double v = term["implemented"].get<double>();
    if (v == 0) continue;
    t.rows.push_back({term["output"].get<std::string>(),
                      "`" + term["monomial"].get<std::string>() + "`", fmt::format("{:g}", v),
                      "`" + signedDigitForm(v) + "`",
                      std::to_string(term.value("signed_digits", 0))});
  }
  t.caption = "Each coefficient as the compiler implements it (report.json's terms).";
  doc.table(t);
}

void distillSection(Document& doc, const ReportInputs& in,
                    const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Distillation");
  const Json& cs = in.candidates["candidates"];
  int failed = 0;
  for (const auto& c : cs)
    failed += !c["ok"].get<bool>();
  doc.paragraph(fmt::format(
      "{} candidates tried ({} grid: libraries x thresholds x normalisation x QAT, the best {} "
      "then refined in closed loop on seeds {}); {} could not be used (too many terms, or no "
      "compile). Each is ranked by the closed-loop return of its quantised law in bit-exact "
      "fixed point on seeds {}, which the report seeds never overlap; ties go to fewer terms, "
      "then to fewer DSP multiplies.",
      cs.size(), in.recipe.grid, in.recipe.refineTop, in.recipe.refineSeeds.text(), failed,
      in.recipe.rankSeeds.text()));
  Table t;
  t.header = {"rank",    "library", "threshold",  "normalised", "QAT",
              "refined", "terms",   "multiplies", "fit MSE",    "return (ranking seeds)"};
  t.numeric = {true, false, true, false, false, false, true, true, true, true};
  size_t shown = std::min<size_t>(cs.size(), 15);
  for (size_t i = 0; i < shown; ++i) {
    const Json& c = cs[i];
    bool ok = c["ok"].get<bool>();
    t.rows.push_back({std::to_string(i + 1), c["library"].get<std::string>(),
                      fmt::format("{:.3g}", c["threshold"].get<double>()),
                      cell(c["normalize_columns"]), cell(c["qat"]), cell(c["refined"]),
                      std::to_string(c["terms"].get<int>()),
                      ok ? std::to_string(c["multiplies"].get<int>()) : "-",
                      fmt::format("{:.4g}", c["mse"].get<double>()),
                      ok ? cell(c["return"]) : c["error"].get<std::string>().substr(0, 40)});
  }
  t.caption =
      fmt::format("The {} best of {} (all of them: distill/candidates.md).", shown, cs.size());
  doc.table(t);
  const Json& w = cs.at(0);
  std::string why = fmt::format(
      "The winner ({} terms, {} DSP multiplies{}) has the best quantised closed-loop return, "
      "{:.1f}.",
      w["terms"].get<int>(), w["multiplies"].get<int>(),
      w["refined"].get<bool>() ? ", refined in closed loop" : "", w["return"].get<double>());
  if (cs.size() > 1 && cs[1]["ok"].get<bool>())
    why +=
        fmt::format(" The runner-up ({} terms{}) scores {:.1f}.", cs[1]["terms"].get<int>(),
                    cs[1]["refined"].get<bool>() ? ", refined" : "", cs[1]["return"].get<double>());
  doc.paragraph(why);
  if (figs.count("coefficients"))
    doc.image(figs.at("coefficients").file, figs.at("coefficients").caption);
}

void sweepSection(Document& doc, const ReportInputs& in,
                  const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Quantisation");
  const Json& s = in.sweep;
  doc.paragraph(fmt::format(
      "The winner's recipe ({}, threshold {:.3g}{}) fitted again at other SBQ exponent ranges, "
      "post-training (PTQ: fit, then quantise) and quantisation-aware (QAT: quantise, freeze, "
      "refit the rest), and the winner compiled at other port precisions. Returns in bit-exact "
      "fixed point over seeds {}; the same recipe unquantised scores {} in floating point.",
      s["library"].get<std::string>(), s["threshold"].get<double>(),
      s["refined"].get<bool>()
          ? fmt::format(", refined with {} evaluations", s["refine_evaluations"].get<int>())
      : s.value("winner_refined", false)
          ? "; the refits are the fit alone, not refined in closed loop as the winner was"
          : "",
      s["seeds"].get<std::string>(), cell(s["float_return"])));
  // A plant with a success rate (the DelFly) gets it beside each return.
  bool success = s.contains("float_success") && !s["float_success"].is_null();
  Table t;
  t.header = {"SBQ exponents", "PTQ terms", "PTQ return", "QAT terms", "QAT return"};
  if (success)
    t.header = {"SBQ exponents", "PTQ terms",  "PTQ return", "PTQ success",
                "QAT terms",     "QAT return", "QAT success"};
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = false;
  for (const auto& row : s["sbq_ranges"]) {
    std::vector<std::string> cells{"[" + row["range"].get<std::string>() + "]"};
    for (const char* kind : {"ptq", "qat"}) {
      const Json& p = row[kind];
      cells.push_back(cell(p["terms"], 0));
      cells.push_back(cell(p["return"]));
      if (success) cells.push_back(percent(p.value("success", Json())));
    }
    t.rows.push_back(cells);
  }
  doc.table(t);
  if (figs.count("sweep_sbq")) doc.image(figs.at("sweep_sbq").file, figs.at("sweep_sbq").caption);
  Table b;
  b.header = {"port fraction bits", "return"};
  if (success) b.header.push_back("success");
  b.numeric = std::vector<bool>(b.header.size(), true);
  for (const auto& row : s["port_bits"]) {
    b.rows.push_back({std::to_string(row["frac_bits"].get<int>()), cell(row["return"])});
    if (success) b.rows.back().push_back(percent(row.value("success", Json())));
  }
  b.caption = "'-': the port cannot hold the input range at that precision in 16 bits.";
  doc.table(b);
  if (figs.count("sweep_bits"))
    doc.image(figs.at("sweep_bits").file, figs.at("sweep_bits").caption);
}

void hardwareSection(Document& doc, const ReportInputs& in, const Json& s,
                     const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Hardware");
  const Json& syn = in.synth;
  const Json& base = syn["baseline"];
  doc.paragraph(fmt::format(
      "The student compiled for `{}` (compile/), synthesised by yosys and placed by nextpnr "
      "({} placements, median Fmax), beside a naive baseline of the same law: {}.",
      in.recipe.target, in.recipe.synthSeeds, base.value("style", "")));
  Table t;
  t.header = {"", "this design", "naive baseline"};
  t.numeric = {false, true, true};
  auto cells = [](const Json& j, const char* type) {
    return j.contains("cells") && j["cells"].contains(type)
               ? std::to_string(j["cells"][type].get<int>())
               : std::string("0");
  };
  t.rows.push_back({"DSP blocks", std::to_string(syn["dsps"].get<int>()),
                    std::to_string(base["dsps"].get<int>())});
  t.rows.push_back({"logic cells (placed)", cell(s["logic_cells"], 0),
                    s["baseline"]["logic_cells"].is_null()
                        ? "not placed"
                        : cell(s["baseline"]["logic_cells"], 0)});
  t.rows.push_back(
      {"LUTs", std::to_string(syn["luts"].get<int>()), std::to_string(base["luts"].get<int>())});
  t.rows.push_back({"flip-flops", std::to_string(syn["ffs"].get<int>()),
                    std::to_string(base["ffs"].get<int>())});
  t.rows.push_back({"carry cells", cells(syn, "SB_CARRY"), cells(base, "SB_CARRY")});
  bool fits = s["dsp_available"].is_null() || s["dsp"].get<int>() <= s["dsp_available"].get<int>();
  t.rows.push_back(
      {"fits the device", fits ? "yes" : "no", base.value("fits", true) ? "yes" : "no"});
  t.rows.push_back({"Fmax [MHz]", cell(s["fmax_mhz"]), cell(base.value("fmax_mhz", Json()))});
  t.rows.push_back({"latency [cycles]", std::to_string(s["latency_cycles"].get<int>()), "-"});
  t.rows.push_back({"latency at Fmax [us]", cell(s["latency_us_at_fmax"], 3), "-"});
  if (!s["control_period_s"].is_null() && !s["latency_us_at_fmax"].is_null()) {
    // The run's control rate; the DelFly's flight code also runs at 500 Hz, so both are shown.
    double latency = s["latency_us_at_fmax"].get<double>() * 1e-6;
    double hz = 1 / s["control_period_s"].get<double>();
    std::vector<double> rates{hz};
    if (in.recipe.env == sim::EnvId::DelFly)
      for (double other : {200.0, 500.0})
        if (std::abs(other - hz) > 1e-9) rates.push_back(other);
    for (double rate : rates)
      t.rows.push_back({fmt::format("latency / control period at {:g} Hz", rate),
                        fmt::format("{:.2g} %", 100 * latency * rate), "-"});
  }
  t.rows.push_back({"error_bound (proven)", scientific(s["error_bound"]), "-"});
  t.rows.push_back({"worst error seen by verify", scientific(s["max_observed_error"]), "-"});
  t.rows.push_back({"coeff_error (proven)", scientific(in.design["coeff_error"]), "-"});
  t.caption = fmt::format("verify checked {} input vectors (box corners and random) bit for bit: "
                          "RTL == C model == interpreter, and every error within error_bound.",
                          in.verify["vectors"].get<long>());
  doc.table(t);
  if (figs.count("resources")) doc.image(figs.at("resources").file, figs.at("resources").caption);
}

void teacherSection(Document& doc, const ReportInputs& in,
                    const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "The teacher");
  Table t;
  t.header = {"run", "algorithm", "steps", "seconds", "selection mean", "selection std"};
  t.numeric = {false, false, true, true, true, true};
  for (const auto& r : in.train["runs"])
    t.rows.push_back({r["name"].get<std::string>(), r["algo"].get<std::string>(),
                      std::to_string(r["steps"].get<long>()), cell(r["seconds"]),
                      r["diverged"].get<bool>() ? "diverged" : cell(r["select_mean"]),
                      cell(r["select_std"])});
  t.caption = fmt::format("Preset `{}`; runs ranked on seeds {} (the thesis used 10 episodes).",
                          in.train["preset"].get<std::string>(),
                          in.train["select_seeds"].get<std::string>());
  doc.table(t);
  if (figs.count("curves")) doc.image(figs.at("curves").file, figs.at("curves").caption);
}

void timingSection(Document& doc, const ReportInputs& in) {
  doc.heading(2, "How it was made");
  double total = 0;
  for (const auto& [stage, seconds] : in.stageSeconds.items())
    total += seconds.get<double>();
  Table t;
  t.header = {"stage", "seconds", "share"};
  t.numeric = {false, true, true};
  for (const auto& [stage, seconds] : in.stageSeconds.items())
    t.rows.push_back(
        {stage, cell(seconds, seconds.get<double>() < 1 ? 2 : 1),
         fmt::format("{:.0f} %", 100 * seconds.get<double>() / std::max(total, 1e-9))});
  t.caption = "Wall time of each stage when it last ran (this machine); cached stages keep "
              "their time.";
  doc.table(t);
  doc.paragraph("The same results again, or any stage redone (docs/tutorial.md):");
  doc.code(fmt::format("shiftlaw run --env {} --preset {} --target {} --out {}\n"
                       "shiftlaw run ... --force distill    # redo one stage and what follows\n",
                       sim::envName(in.recipe.env), in.recipe.preset, in.recipe.target, in.runDir));
}

} // namespace

Document buildReport(const ReportInputs& in, const Json& s,
                     const std::map<std::string, ReportFigure>& figs) {
  Document doc;
  doc.heading(1, fmt::format("shiftlaw run: {}, preset {}, {}", sim::envName(in.recipe.env),
                             in.recipe.preset, in.recipe.target));
  doc.paragraph(s["verdict"].get<std::string>());
  doc.heading(2, "Closed loop");
  controllers(doc, in);
  for (const char* key : {"histogram", "trajectory"})
    if (figs.count(key)) doc.image(figs.at(key).file, figs.at(key).caption);
  scenariosSection(doc, in.scenarios, figs);
  lawSection(doc, in);
  distillSection(doc, in, figs);
  sweepSection(doc, in, figs);
  hardwareSection(doc, in, s, figs);
  teacherSection(doc, in, figs);
  thesisSection(doc, in.thesis, s, figs);
  timingSection(doc, in);
  return doc;
}

} // namespace shiftlaw::pipeline
