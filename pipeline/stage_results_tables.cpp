// The JSON of the optional stages' files (scenarios, thesis) and of the run's summary
// (pipeline/stage_results.h): the one place their keys are spelt.
#include "pipeline/stage_results.h"
#include "pipeline/stage_results_json.h"

namespace shiftlaw::pipeline {

using namespace result_json;

namespace {

ScenariosResult::Controller controller(const Json& j) {
  return {number(j, "success_rate"),
          number(j, "settling_time_median"),
          number(j, "rms_pitch_error_deg_mean"),
          number(j, "rms_altitude_error_mean"),
          number(j, "effort_gamma_deg_mean"),
          number(j, "effort_delta_f_mean"),
          number(j, "mean"),
          j.contains("hold") ? count(j.at("hold"), "limit_cycles") : std::nullopt};
}

std::vector<ScenariosResult::StartBin> startBins(const Json& bins) {
  std::vector<ScenariosResult::StartBin> out;
  for (const Json& b : bins)
    out.push_back({at<double>(b, "lo"), at<double>(b, "hi"), at<int>(b, "episodes"),
                   number(b, "student"), number(b, "baseline")});
  return out;
}

} // namespace

ScenariosResult ScenariosResult::read(const Json& j) {
  ScenariosResult s;
  s.seeds = valueOr<std::string>(j, "seeds", "");
  s.baseline = valueOr<std::string>(j, "baseline", "baseline");
  for (const Json& row : j.value("scenarios", Json::array())) {
    Scenario sc;
    sc.name = at<std::string>(row, "name");
    sc.rtlEqualsFixed = valueOr(row, "rtl_equals_fixed", false);
    for (const auto& [name, c] : row.at("controllers").items())
      sc.controllers[name] = controller(c);
    s.scenarios.push_back(std::move(sc));
  }
  if (j.contains("recovery")) {
    const Json& r = j.at("recovery");
    s.recovery = Recovery{at<std::string>(r, "scenario"),
                          at<uint64_t>(r, "seed"),
                          at<double>(r, "theta0_deg"),
                          at<double>(r, "q0"),
                          at<double>(r, "u0"),
                          at<double>(r, "w0"),
                          at<bool>(r, "baseline_success")};
  }
  if (j.contains("success_by_start")) {
    const Json& b = j.at("success_by_start");
    s.successByStart = SuccessByStart{at<std::string>(b, "task"), startBins(b.at("theta0_deg")),
                                      startBins(b.at("q0"))};
  }
  return s;
}

namespace {

std::vector<ThesisResult::TeacherRow> teacherRows(const Json& rows) {
  std::vector<ThesisResult::TeacherRow> out;
  for (const Json& r : rows)
    out.push_back({at<std::string>(r, "algo"), at<std::string>(r, "run"), number(r, "mean"),
                   number(r, "std"), number(r, "report_mean"), number(r, "report_std")});
  return out;
}

std::vector<ThesisResult::LoopRow> loopRows(const Json& rows) {
  std::vector<ThesisResult::LoopRow> out;
  for (const Json& r : rows)
    out.push_back({at<std::string>(r, "policy"), number(r, "mean"), number(r, "std"),
                   number(r, "state_mse"), number(r, "state_mse_std"), number(r, "ptq_mean"),
                   number(r, "ptq_std")});
  return out;
}

} // namespace

ThesisResult ThesisResult::read(const Json& j) {
  ThesisResult t;
  t.tables = valueOr(j, "tables", false);
  if (!t.tables) return t;
  const Json& t3 = j.at("table3");
  t.table3.trials = at<std::string>(t3, "trials");
  t.table3.selectSeeds = at<std::string>(t3, "select_seeds");
  t.table3.reportSeeds = at<std::string>(t3, "report_seeds");
  t.table3.thesisTeacher = at<std::string>(t3, "thesis_teacher");
  t.table3.correctedTeacher = at<std::string>(t3, "corrected_teacher");
  t.table3.thesis = teacherRows(t3.at("thesis"));
  t.table3.corrected = teacherRows(t3.at("corrected"));
  const Json& t5 = j.at("table5");
  t.table5.quant = at<std::string>(t5, "quant");
  t.table5.rankSeeds = at<std::string>(t5, "rank_seeds");
  for (const Json& r : t5.at("thesis"))
    t.table5.thesis.push_back({at<std::string>(r, "library"), at<std::string>(r, "optimizer"),
                               at<std::string>(r, "params"), at<bool>(r, "qat"), number(r, "mse"),
                               number(r, "ptq_mse"), at<int>(r, "nonzeros"), at<int>(r, "failed"),
                               at<int>(r, "points")});
  for (const Json& r : t5.at("corrected"))
    t.table5.corrected.push_back({at<std::string>(r, "library"), at<std::string>(r, "optimizer"),
                                  at<std::string>(r, "params"), at<std::string>(r, "error"),
                                  at<bool>(r, "qat"), at<bool>(r, "ok"), at<int>(r, "terms"),
                                  at<int>(r, "multiplies"), number(r, "quantized_mse"),
                                  number(r, "rank_return")});
  const Json& t6 = j.at("table6");
  t.table6.trials = at<std::string>(t6, "trials");
  t.table6.reportSeeds = at<std::string>(t6, "report_seeds");
  t.table6.thesis = loopRows(t6.at("thesis"));
  t.table6.corrected = loopRows(t6.at("corrected"));
  return t;
}

Json RunSummary::json() const {
  Json s;
  s["env"] = env;
  s["preset"] = preset;
  s["target"] = target;
  s["report_seeds"] = reportSeeds;
  // Paths are relative to the directory of summary.json.
  s["teacher"] = "train/best";
  s["law"] = "distill/student.law";
  s["rtl"] = "compile";
  if (!teacherAlgo.empty()) s["teacher_algo"] = teacherAlgo;
  s["teacher_mean"] = teacherMean;
  s["teacher_std"] = teacherStd;
  s["student_float_mean"] = studentFloatMean;
  s["student_float_std"] = studentFloatStd;
  s["student_fixed_mean"] = studentFixedMean;
  s["student_rtl_mean"] = studentRtlMean;
  s["student_rtl_std"] = studentRtlStd;
  s["rtl_equals_fixed"] = rtlEqualsFixed;
  s["rtl_minus_teacher"] = rtlMinusTeacher;
  s["terms"] = terms;
  s["coefficients"] = coefficients;
  s["dsp"] = dsp;
  s["dsp_available"] = countJson(dspAvailable);
  s["logic_cells"] = countJson(logicCells);
  s["luts"] = luts;
  s["placed"] = placed;
  s["fits"] = fits ? Json(*fits) : Json();
  s["ffs"] = ffs;
  s["fmax_mhz"] = numberJson(fmaxMhz);
  s["latency_cycles"] = latencyCycles;
  s["latency_us_at_fmax"] = numberJson(latencyUsAtFmax);
  s["control_period_s"] = numberJson(controlPeriodS);
  s["error_bound"] = numberJson(errorBound);
  s["max_observed_error"] = maxObservedError;
  s["verified_vectors"] = verifiedVectors;
  s["baseline"] = {{"dsp", baseline.dsp},
                   {"logic_cells", countJson(baseline.logicCells)},
                   {"ffs", baseline.ffs},
                   {"fits", baseline.fits ? Json(*baseline.fits) : Json()}};
  if (studentRtlSuccessRate) s["student_rtl_success_rate"] = *studentRtlSuccessRate;
  if (studentRtlSettlingTimeMedian)
    s["student_rtl_settling_time_median"] = *studentRtlSettlingTimeMedian;
  if (scenarios) {
    Json rows = Json::array();
    for (const ScenarioRow& r : scenarios->rows)
      rows.push_back({{"name", r.name},
                      {"rtl_success_rate", numberJson(r.rtlSuccessRate)},
                      {"rtl_settling_time_median", numberJson(r.rtlSettlingTimeMedian)},
                      {"baseline_success_rate", numberJson(r.baselineSuccessRate)},
                      {"baseline_settling_time_median", numberJson(r.baselineSettlingTimeMedian)},
                      {"rtl_limit_cycles", countJson(r.rtlLimitCycles)},
                      {"baseline_limit_cycles", countJson(r.baselineLimitCycles)},
                      {"rtl_equals_fixed", r.rtlEqualsFixed}});
    s["scenarios"] = {{"baseline", scenarios->baseline}, {"rows", rows}};
  }
  if (thesis)
    s["thesis"] = {{"tables", "thesis/thesis.json"},
                   {"thesis_teacher", thesis->thesisTeacher},
                   {"corrected_teacher", thesis->correctedTeacher}};
  if (loop)
    s["loop"] = {{"point", loop->point},
                 {"spectral_radius", loop->spectralRadius},
                 {"fixed_spectral_radius", loop->fixedSpectralRadius},
                 {"teacher_spectral_radius", numberJson(loop->teacherSpectralRadius)},
                 {"gain_margin_down", numberJson(loop->gainMarginDown)},
                 {"gain_margin_up", numberJson(loop->gainMarginUp)},
                 {"delay_margin_steps", loop->delayMarginSteps},
                 {"delay_margin_ms", numberJson(loop->delayMarginMs)},
                 {"population_vehicles", countJson(loop->populationVehicles)},
                 {"population_unstable", countJson(loop->populationUnstable)},
                 {"baseline_population_unstable", countJson(loop->baselinePopulationUnstable)}};
  auto hold = [](const Hold& h) {
    return Json{{"fraction", h.fraction},
                {"limit_cycles", h.limitCycles},
                {"median_peak_to_peak", numberJson(h.medianPeakToPeak)},
                {"median_action_step", h.medianActionStep}};
  };
  if (rtlHold) s["hold_rtl"] = hold(*rtlHold);
  if (teacherHold) s["hold_teacher"] = hold(*teacherHold);
  Json seconds = Json::object();
  for (const auto& [stage, t] : stageSeconds)
    seconds[stage] = t;
  s["stage_seconds"] = seconds;
  s["wall_seconds"] = wallSeconds;
  if (!verdict.empty()) s["verdict"] = verdict;
  return s;
}

} // namespace shiftlaw::pipeline
