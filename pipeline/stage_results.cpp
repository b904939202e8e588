// The JSON of the teacher's, the student's and the hardware's stage files (pipeline/
// stage_results.h): the one place their keys are spelt.
#include "pipeline/stage_results.h"

#include "pipeline/stage_results_json.h"
#include "sim/verify/verify.h"

#include "support/atomic_file.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

#include <cmath>

namespace shiftlaw::pipeline {

using namespace result_json;

Json readStageJson(const std::string& path) {
  std::string text = readFile(path);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    badStageFile(path, e);
  }
}

void badStageFile(const std::string& path, const std::exception& why) {
  userError(nullptr, {}, "E-run-cache",
            fmt::format("'{}' does not read as that stage's result ({}); it was changed by hand "
                        "or written by another version: rerun the stage with --force",
                        path, why.what()));
}

std::string TrainResult::teacherAlgo() const {
  for (const Run& r : runs)
    if (r.name == teacher) return r.algo;
  return "";
}

const TrainResult::Run& TrainResult::run(const std::string& name) const {
  for (const Run& r : runs)
    if (r.name == name) return r;
  internalError(fmt::format("train/results.json has no run '{}'", name), __FILE__, __LINE__);
}

TrainResult TrainResult::read(const Json& j) {
  TrainResult t;
  t.teacher = at<std::string>(j, "teacher");
  t.preset = at<std::string>(j, "preset");
  t.selectSeeds = at<std::string>(j, "select_seeds");
  for (const Json& r : j.at("runs"))
    t.runs.push_back({at<std::string>(r, "name"), at<std::string>(r, "algo"), at<long>(r, "steps"),
                      at<double>(r, "seconds"), at<bool>(r, "diverged"), number(r, "select_mean"),
                      number(r, "select_std")});
  Json best = j.value("best_per_algo", Json::object());
  for (const auto& [algo, b] : best.items())
    t.bestPerAlgo.push_back({algo, at<std::string>(b, "run"), at<double>(b, "select_mean"),
                             at<double>(b, "report_mean"), at<double>(b, "report_std")});
  return t;
}

CandidatesResult CandidatesResult::read(const Json& j) {
  CandidatesResult c;
  c.rankSeeds = at<std::string>(j, "rank_seeds");
  c.quant = at<std::string>(j, "quant");
  for (const Json& k : j.at("candidates")) {
    Candidate x;
    x.library = at<std::string>(k, "library");
    x.threshold = at<double>(k, "threshold");
    x.alpha = at<double>(k, "alpha");
    x.normalizeColumns = at<bool>(k, "normalize_columns");
    x.qat = at<bool>(k, "qat");
    x.refined = at<bool>(k, "refined");
    x.terms = at<int>(k, "terms");
    x.multiplies = at<int>(k, "multiplies");
    x.mse = at<double>(k, "mse");
    x.ret = number(k, "return");
    x.spectralRadius = number(k, "spectral_radius");
    x.fixedSpectralRadius = number(k, "fixed_spectral_radius");
    x.unstableVehicles = count(k, "unstable_vehicles");
    x.ok = at<bool>(k, "ok");
    x.error = at<std::string>(k, "error");
    x.law = at<std::string>(k, "law");
    c.candidates.push_back(std::move(x));
  }
  return c;
}

Json CandidatesResult::json() const {
  Json all = Json::array();
  for (const Candidate& k : candidates) {
    Json j;
    j["library"] = k.library;
    j["threshold"] = k.threshold;
    j["alpha"] = k.alpha;
    j["normalize_columns"] = k.normalizeColumns;
    j["qat"] = k.qat;
    j["refined"] = k.refined;
    j["terms"] = k.terms;
    j["multiplies"] = k.multiplies;
    j["mse"] = k.mse;
    j["return"] = numberJson(k.ret);
    j["spectral_radius"] = numberJson(k.spectralRadius);
    j["fixed_spectral_radius"] = numberJson(k.fixedSpectralRadius);
    j["unstable_vehicles"] = countJson(k.unstableVehicles);
    j["ok"] = k.ok;
    j["error"] = k.error;
    j["law"] = k.law;
    all.push_back(j);
  }
  Json doc;
  doc["rank_seeds"] = rankSeeds;
  doc["quant"] = quant;
  doc["candidates"] = all;
  return doc;
}

int DesignResult::implementedTerms() const {
  int n = 0;
  for (const Term& t : terms)
    n += t.implemented != 0;
  return n;
}

DesignResult DesignResult::read(const Json& j) {
  DesignResult d;
  for (const Json& p : j.at("inputs"))
    d.inputs.push_back(at<std::string>(p, "name"));
  for (const Json& p : j.at("outputs"))
    d.outputs.push_back(at<std::string>(p, "name"));
  for (const Json& t : j.at("terms"))
    d.terms.push_back({at<std::string>(t, "output"), at<std::string>(t, "monomial"),
                       at<double>(t, "coefficient"), at<double>(t, "implemented"),
                       valueOr(t, "signed_digits", 0)});
  d.latencyCycles = at<int>(j, "latency_cycles");
  d.errorBound = number(j, "error_bound");
  d.coeffError = number(j, "coeff_error");
  return d;
}

VerifyRecord VerifyRecord::read(const Json& j) {
  VerifyRecord v;
  v.passed = at<bool>(j, "passed");
  v.vectors = at<uint64_t>(j, "vectors");
  v.corners = at<uint64_t>(j, "corners");
  v.errorBound = at<double>(j, "error_bound");
  v.maxObservedError = at<double>(j, "max_observed_error");
  v.searchedError = valueOr(j, "searched_error", 0.0);
  v.searchEvaluations = valueOr<uint64_t>(j, "search_evaluations", 0);
  v.witness = valueOr<std::string>(j, "witness", "");
  v.failure = valueOr<std::string>(j, "failure", "");
  if (j.contains("netlist") && j["netlist"].is_object()) {
    const Json& n = j["netlist"];
    VerifyRecord::Netlist r;
    r.target = at<std::string>(n, "target");
    r.cells = at<std::string>(n, "cells");
    r.unmodelled = valueOr<std::vector<std::string>>(n, "unmodelled", {});
    r.simulated = at<bool>(n, "simulated");
    r.passed = at<bool>(n, "passed");
    r.vectors = valueOr<uint64_t>(n, "vectors", 0);
    r.seconds = valueOr(n, "seconds", 0.0);
    v.netlist = r;
  }
  if (j.contains("gappa") && j["gappa"].is_object()) {
    const Json& g = j["gappa"];
    Certificate c;
    c.proved = at<bool>(g, "proved");
    if (g.contains("halved_rejected") && g["halved_rejected"].is_boolean())
      c.halvedRejected = g["halved_rejected"].get<bool>();
    c.gappaBound = at<double>(g, "gappa_bound");
    c.ratio = at<double>(g, "ratio");
    v.certificate = c;
  }
  return v;
}

VerifyRecord VerifyRecord::of(const sim::VerifyResult& r) {
  VerifyRecord record;
  record.passed = r.passed;
  record.vectors = r.vectorsChecked;
  record.corners = r.corners;
  record.errorBound = r.errorBound;
  record.maxObservedError = r.maxObservedError;
  record.searchedError = r.searchedError;
  record.searchEvaluations = r.searchEvaluations;
  record.witness = r.witness;
  record.failure = r.failure;
  if (r.netlist)
    record.netlist =
        Netlist{r.netlist->target, r.netlist->cells,   r.netlist->unmodelled, r.netlist->simulated,
                r.netlist->passed, r.netlist->vectors, r.netlist->seconds};
  if (r.certificate && r.certificate->ran()) {
    const sim::GappaCheck& g = *r.certificate;
    record.certificate = Certificate{
        g.proved, g.halvedRejected,
        g.gappaBounds.empty() ? 0 : *std::max_element(g.gappaBounds.begin(), g.gappaBounds.end()),
        g.worstRatio()};
  }
  return record;
}

Json VerifyRecord::json() const {
  Json j;
  j["passed"] = passed;
  j["vectors"] = vectors;
  j["corners"] = corners;
  j["error_bound"] = errorBound;
  j["max_observed_error"] = maxObservedError;
  j["searched_error"] = searchedError;
  j["search_evaluations"] = searchEvaluations;
  j["witness"] = witness;
  j["failure"] = failure;
  if (netlist)
    j["netlist"] = {{"target", netlist->target},         {"cells", netlist->cells},
                    {"unmodelled", netlist->unmodelled}, {"simulated", netlist->simulated},
                    {"passed", netlist->passed},         {"vectors", netlist->vectors},
                    {"seconds", netlist->seconds}};
  if (certificate)
    j["gappa"] = {{"proved", certificate->proved},
                  {"halved_rejected", certificate->halvedRejected
                                          ? Json(*certificate->halvedRejected)
                                          : Json(nullptr)},
                  {"gappa_bound", certificate->gappaBound},
                  {"ratio", certificate->ratio}};
  return j;
}

Count SynthResult::Counts::logicCells() const {
  return placedLogicCells;
}

int SynthResult::Counts::cellsOfType(const std::string& type) const {
  auto it = cells.find(type);
  return it == cells.end() ? 0 : it->second;
}

namespace {

SynthResult::Counts synthCounts(const Json& j) {
  SynthResult::Counts c;
  c.dsps = at<int>(j, "dsps");
  c.luts = valueOr(j, "luts", 0);
  c.ffs = at<int>(j, "ffs");
  c.carries = at<int>(j, "carries");
  if (j.contains("cells"))
    for (const auto& [type, n] : j.at("cells").items())
      c.cells[type] = n.get<int>();
  double fmax = valueOr(j, "fmax_mhz", 0.0);
  if (fmax > 0) c.fmaxMhz = fmax;
  if (j.contains("fits") && j.at("fits").is_boolean()) c.fits = j.at("fits").get<bool>();
  c.placed = valueOr(j, "placed", c.fmaxMhz.has_value());
  // nextpnr's utilisation of an iCE40: its logic cells and DSP blocks by their bel names.
  if (j.contains("utilization")) {
    const Json& u = j.at("utilization");
    if (u.contains("ICESTORM_LC")) c.placedLogicCells = at<long>(u.at("ICESTORM_LC"), "used");
    if (u.contains("ICESTORM_DSP")) c.dspAvailable = at<long>(u.at("ICESTORM_DSP"), "available");
  }
  c.style = valueOr<std::string>(j, "style", "");
  return c;
}

} // namespace

SynthResult SynthResult::read(const Json& j) {
  return {synthCounts(j), synthCounts(j.at("baseline"))};
}

EpisodesResult EpisodesResult::read(const Json& j) {
  EpisodesResult e;
  e.mean = at<double>(j, "mean");
  e.std = at<double>(j, "std");
  e.median = at<double>(j, "median");
  e.min = at<double>(j, "min");
  e.max = at<double>(j, "max");
  e.successRate = number(j, "success_rate");
  e.settlingTimeMedian = number(j, "settling_time_median");
  for (const Json& episode : j.at("episodes"))
    e.returns.push_back(at<double>(episode, "return"));
  e.rtlEqualsFixed = valueOr(j, "rtl_equals_fixed", false);
  if (j.contains("hold")) {
    const Json& h = j.at("hold");
    EpisodesResult::Hold hold;
    hold.signal = valueOr<std::string>(h, "signal", "");
    hold.unit = valueOr<std::string>(h, "unit", "");
    hold.tolerancePeakToPeak = valueOr(h, "tolerance_peak_to_peak", 0.0);
    hold.toleranceActionStep = valueOr(h, "tolerance_action_step", std::vector<double>{});
    hold.fraction = at<double>(h, "fraction");
    hold.limitCycles = at<int>(h, "limit_cycles");
    hold.medianPeakToPeak = number(h, "median_peak_to_peak");
    hold.medianActionStep = at<std::vector<double>>(h, "median_action_step");
    e.hold = std::move(hold);
  }
  return e;
}

namespace {

LoopResult::Loop loopRecord(const Json& j, const Json& point,
                            const std::vector<std::string>& states,
                            const std::vector<std::string>& actions) {
  LoopResult::Loop l;
  const Json& rest = j.at("rest");
  if (!rest.is_null()) {
    l.restsAtPoint = at<bool>(rest, "at_point");
    // The states it rests away from the point on (a float network's 1e-8 is not one of them).
    for (const auto& [name, value] : rest.at("state").items())
      if (std::abs(value.get<double>() - point.at(name).get<double>()) > 1e-6)
        l.rest +=
            fmt::format("{}{} = {:.4g}", l.rest.empty() ? "" : ", ", name, value.get<double>());
    if (l.rest.empty()) l.restsAtPoint = true;
  }
  for (const std::string& a : actions) {
    std::vector<double> row;
    for (const std::string& s : states)
      row.push_back(j.at("gain").at(a).at(s).get<double>());
    l.gain.push_back(std::move(row));
  }
  l.spectralRadius = at<double>(j, "spectral_radius");
  l.stable = at<bool>(j, "stable");
  for (const Json& z : j.at("eigenvalues"))
    l.eigenvalues.push_back({at<double>(z, "re"), at<double>(z, "im")});
  l.gainMarginDown = number(j, "gain_margin_down");
  l.gainMarginUp = number(j, "gain_margin_up");
  l.delayMarginSteps = at<int>(j, "delay_margin_steps");
  l.delayMarginUnbounded = at<bool>(j, "delay_margin_unbounded");
  l.delayMarginMs = number(j, "delay_margin_ms");
  if (j.contains("rounding_bound"))
    for (const std::string& s : states)
      l.roundingBound.push_back(number(j.at("rounding_bound"), s.c_str()));
  return l;
}

} // namespace

LoopResult LoopResult::read(const Json& j) {
  LoopResult r;
  r.plant = at<std::string>(j, "plant");
  if (j.contains("why_none")) {
    r.whyNone = at<std::string>(j, "why_none");
    return r;
  }
  r.point = at<std::string>(j.at("operating_point"), "name");
  r.states = at<std::vector<std::string>>(j, "states");
  r.stateUnits = at<std::vector<std::string>>(j, "state_units");
  r.actions = at<std::vector<std::string>>(j, "actions");
  r.controlPeriod = at<double>(j, "control_period_s");
  r.commandDelay = at<int>(j, "command_delay_steps");
  const Json& point = j.at("operating_point").at("state");
  r.written = loopRecord(j.at("written"), point, r.states, r.actions);
  r.implemented = loopRecord(j.at("implemented"), point, r.states, r.actions);
  if (j.contains("teacher")) r.teacher = loopRecord(j.at("teacher"), point, r.states, r.actions);
  if (j.contains("population")) {
    const Json& p = j.at("population");
    LoopResult::Population q;
    q.seeds = at<std::string>(p, "seeds");
    q.perturb = at<double>(p, "perturb");
    q.delaySteps = at<int>(p, "delay_steps");
    q.delayMs = at<double>(p, "delay_ms");
    q.vehicles = at<long>(p, "vehicles");
    q.unstable = at<long>(p, "unstable");
    q.worstRadius = at<double>(p, "worst_spectral_radius");
    q.baselineUnstable = count(p, "baseline_unstable");
    q.baselineWorstRadius = number(p, "baseline_worst_spectral_radius");
    r.population = q;
  }
  return r;
}

namespace {

SweepRecord::Point sweepPoint(const Json& j) {
  return {count(j, "terms"), number(j, "return"), number(j, "success")};
}

Json pointJson(const SweepRecord::Point& p) {
  Json j;
  j["terms"] = countJson(p.terms);
  j["return"] = numberJson(p.ret);
  j["success"] = numberJson(p.success);
  return j;
}

} // namespace

SweepRecord SweepRecord::read(const Json& j) {
  SweepRecord s;
  s.seeds = at<std::string>(j, "seeds");
  s.library = at<std::string>(j, "library");
  s.threshold = at<double>(j, "threshold");
  s.refined = at<bool>(j, "refined");
  s.winnerRefined = valueOr(j, "winner_refined", false);
  s.refineEvaluations = at<int>(j, "refine_evaluations");
  s.floatReturn = number(j, "float_return");
  s.floatSuccess = number(j, "float_success");
  s.floatTerms = valueOr(j, "float_terms", 0);
  for (const Json& r : j.at("sbq_ranges"))
    s.sbqRanges.push_back(
        {at<std::string>(r, "range"), sweepPoint(r.at("ptq")), sweepPoint(r.at("qat"))});
  for (const Json& b : j.at("port_bits"))
    s.portBits.push_back({at<int>(b, "frac_bits"), number(b, "return"), number(b, "success")});
  return s;
}

Json SweepRecord::json() const {
  Json ranges = Json::array();
  for (const Range& r : sbqRanges) {
    Json row;
    row["range"] = r.range;
    row["ptq"] = pointJson(r.ptq);
    row["qat"] = pointJson(r.qat);
    ranges.push_back(row);
  }
  Json bits = Json::array();
  for (const Bits& b : portBits)
    bits.push_back({{"frac_bits", b.fracBits},
                    {"return", numberJson(b.ret)},
                    {"success", numberJson(b.success)}});
  Json doc;
  doc["seeds"] = seeds;
  doc["library"] = library;
  doc["threshold"] = threshold;
  doc["refined"] = refined;
  doc["winner_refined"] = winnerRefined;
  doc["refine_evaluations"] = refineEvaluations;
  doc["float_return"] = numberJson(floatReturn);
  doc["float_success"] = numberJson(floatSuccess);
  doc["float_terms"] = floatTerms;
  doc["sbq_ranges"] = ranges;
  doc["port_bits"] = bits;
  return doc;
}

} // namespace shiftlaw::pipeline
