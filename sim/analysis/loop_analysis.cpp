#include "sim/analysis/loop_analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace shiftlaw::sim {

namespace detail {

LoopFigures loopFigures(const LinearLoop& loop, std::vector<double> output,
                        const std::vector<double>& outputErrorBound) {
  LoopFigures f;
  f.output = std::move(output);
  f.gain = loop.L;
  Eigen::MatrixXd M = closedLoopMatrix(loop, loop.delay);
  f.eigenvalues = eigenvalues(M);
  f.spectralRadius = f.eigenvalues.empty() ? 0 : std::abs(f.eigenvalues.front());
  f.margins = margins(loop);
  if (!outputErrorBound.empty()) f.roundingBound = disturbanceBound(loop, outputErrorBound);
  return f;
}

} // namespace detail

LoopAnalysis analyzeLoop(EnvId env, const PlantSetup& setup, const runtime::ExpandedLaw& law,
                         const std::vector<double>& outputErrorBound) {
  return withPlant(env, setup,
                   [&](auto prototype) { return analyzeLoop(prototype, law, outputErrorBound); });
}

std::optional<ObservationMap> observationMapAt(EnvId env, const PlantSetup& setup) {
  return withPlant(env, setup, [&](auto prototype) -> std::optional<ObservationMap> {
    using Plant = decltype(prototype);
    if constexpr (kDiscrete<Plant> || !Linearizable<Plant>) {
      return std::nullopt;
    } else {
      std::optional<OperatingPoint> op = prototype.operatingPoint();
      if (!op) return std::nullopt;
      return observationMap(prototype, *op);
    }
  });
}

namespace {

using Json = nlohmann::ordered_json;

/// A number, or null where it is not finite (JSON has no infinity).
Json finite(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json figuresJson(const LoopAnalysis& a, const LoopFigures& f) {
  Json j;
  j["output"] = f.output;
  if (f.rest.empty()) {
    j["rest"] = nullptr;
  } else {
    Json rest = Json::object();
    for (size_t i = 0; i < f.rest.size(); ++i)
      rest[a.pointStates[i]] = f.rest[i];
    j["rest"] = {{"state", rest}, {"action", f.restAction}, {"at_point", f.restsAtPoint}};
  }
  Json gain = Json::object();
  for (long r = 0; r < f.gain.rows(); ++r) {
    Json row = Json::object();
    for (long c = 0; c < f.gain.cols(); ++c)
      row[a.states[static_cast<size_t>(c)]] = f.gain(r, c);
    gain[a.actions[static_cast<size_t>(r)]] = row;
  }
  j["gain"] = gain;
  j["spectral_radius"] = f.spectralRadius;
  j["stable"] = f.stable();
  Json eig = Json::array();
  for (auto z : f.eigenvalues)
    eig.push_back({{"re", z.real()}, {"im", z.imag()}, {"abs", std::abs(z)}});
  j["eigenvalues"] = eig;
  const Margins& m = f.margins;
  j["gain_margin_down"] = m.gainDown ? Json(*m.gainDown) : Json(nullptr);
  j["gain_margin_up"] = m.gainUp ? Json(*m.gainUp) : Json(nullptr);
  j["delay_margin_steps"] = m.delaySteps;
  j["delay_margin_unbounded"] = m.delayUnbounded();
  j["delay_margin_ms"] =
      m.delaySteps >= 0 ? Json(1000 * m.delaySteps * a.controlDt) : Json(nullptr);
  if (!f.roundingBound.empty()) {
    Json bound = Json::object();
    for (size_t i = 0; i < f.roundingBound.size(); ++i)
      bound[a.states[i]] = finite(f.roundingBound[i]);
    j["rounding_bound"] = bound;
  }
  return j;
}

std::string number(double v) {
  return fmt::format("{:.6g}", v);
}

std::string gainMargins(const Margins& m) {
  if (!m.gainUp && !m.gainDown && m.delaySteps < 0) return "-";
  std::string down = m.gainDown ? fmt::format("x{:.4g}", *m.gainDown) : "x0";
  std::string up =
      m.gainUp ? fmt::format("x{:.4g}", *m.gainUp) : fmt::format("beyond x{:g}", kMaxGainFactor);
  return down + " .. " + up;
}

std::string delayMargin(const Margins& m, double dt) {
  if (m.delaySteps < 0) return "-";
  std::string steps = fmt::format("{}{} step{}", m.delayUnbounded() ? ">= " : "", m.delaySteps,
                                  m.delaySteps == 1 ? "" : "s");
  return dt > 0 ? fmt::format("{} ({:g} ms)", steps, 1000 * m.delaySteps * dt) : steps;
}

/// Where the loop rests: the point, the states it is off by, or none found.
std::string restText(const LoopAnalysis& a, const LoopFigures& f) {
  if (f.rest.empty()) return "no equilibrium near (linearised at the point)";
  std::string s;
  for (size_t i = 0; i < f.rest.size(); ++i)
    if (std::abs(f.rest[i] - a.state[i]) > 1e-6) // not a float network's 1e-8
      s += fmt::format("{}{} = {}", s.empty() ? "" : ", ", a.pointStates[i], number(f.rest[i]));
  return s.empty() ? a.point : s;
}

std::string eigenvalueList(const LoopFigures& f, size_t most) {
  std::string s;
  for (size_t k = 0; k < f.eigenvalues.size() && k < most; ++k) {
    auto z = f.eigenvalues[k];
    if (z.imag() < 0 && k > 0 && std::abs(f.eigenvalues[k - 1] - std::conj(z)) < 1e-12)
      continue; // the conjugate of the previous one: shown as +-
    if (!s.empty()) s += ", ";
    s += std::abs(z.imag()) < 1e-12 ? fmt::format("{:.4f}", z.real())
                                    : fmt::format("{:.4f}±{:.4f}i", z.real(), std::abs(z.imag()));
  }
  return s;
}

} // namespace

Json loopAnalysisJson(const LoopAnalysis& a) {
  Json j;
  j["plant"] = a.plant;
  if (!a.none.empty()) {
    j["analysis"] = nullptr;
    j["why_none"] = a.none;
    return j;
  }
  Json point;
  point["name"] = a.point;
  Json state = Json::object();
  for (size_t i = 0; i < a.state.size(); ++i)
    state[a.pointStates[i]] = a.state[i];
  point["state"] = state;
  Json action = Json::object();
  for (size_t i = 0; i < a.action.size(); ++i)
    action[a.actions[i]] = a.action[i];
  point["action"] = action;
  j["operating_point"] = point;
  j["states"] = a.states;
  j["state_units"] = a.units;
  j["actions"] = a.actions;
  j["neutral_states"] = a.neutral;
  j["command_delay_steps"] = a.delay;
  j["control_period_s"] = a.controlDt;
  j["written"] = figuresJson(a, a.written);
  j["implemented"] = figuresJson(a, a.implemented);
  if (a.teacher) j["teacher"] = figuresJson(a, *a.teacher);
  return j;
}

std::string loopAnalysisText(const LoopAnalysis& a) {
  if (!a.none.empty()) return fmt::format("analyze {}: no linear analysis: {}\n", a.plant, a.none);
  std::string point;
  for (size_t i = 0; i < a.action.size(); ++i)
    point += fmt::format("{}{} = {} {}", i ? ", " : "", a.actions[i], number(a.action[i]),
                         a.actionUnits[i]);
  std::string out = fmt::format(
      "analyze {} about {} (commanding {}), control period {:g} s{}{}\n", a.plant, a.point, point,
      a.controlDt, a.delay ? fmt::format(", command delay {} steps", a.delay) : "",
      a.neutral.empty() ? "" : ", set apart: " + fmt::format("{}", fmt::join(a.neutral, ", ")));
  // One column a controller: the law as written, as implemented, and the teacher if given.
  std::vector<const LoopFigures*> loops{&a.written, &a.implemented};
  if (a.teacher) loops.push_back(&*a.teacher);
  std::vector<std::vector<std::string>> rows;
  auto row = [&](std::string what, auto cell) {
    std::vector<std::string> r{std::move(what)};
    for (const LoopFigures* f : loops)
      r.push_back(cell(*f));
    rows.push_back(std::move(r));
  };
  auto verdict = [](const LoopFigures& f) {
    return fmt::format("{:.6f} ({})", f.spectralRadius,
                       f.stable()                                  ? "stable"
                       : f.spectralRadius < 1 + kMarginalTolerance ? "marginal"
                                                                   : "NOT stable");
  };
  rows.push_back({"", "law as written", "as implemented"});
  if (a.teacher) rows.back().push_back("teacher");
  for (size_t k = 0; k < a.actions.size(); ++k)
    row(fmt::format("{} at the point", a.actions[k]),
        [&](const LoopFigures& f) { return number(f.output[k]); });
  // The gains: the entries some controller has (a DelFly law reads few of its eight states).
  for (size_t k = 0; k < a.actions.size(); ++k)
    for (size_t i = 0; i < a.states.size(); ++i)
      if (std::any_of(loops.begin(), loops.end(), [&](const LoopFigures* f) {
            return std::abs(f->gain(static_cast<long>(k), static_cast<long>(i))) > 1e-9;
          }))
        row(fmt::format("d {} / d {}", a.actions[k], a.states[i]), [&](const LoopFigures& f) {
          return number(f.gain(static_cast<long>(k), static_cast<long>(i)));
        });
  row("rests at", [&](const LoopFigures& f) { return restText(a, f); });
  row("spectral radius", verdict);
  row("eigenvalues (largest)", [](const LoopFigures& f) { return eigenvalueList(f, 3); });
  row("gain margin", [](const LoopFigures& f) { return gainMargins(f.margins); });
  row("delay margin", [&](const LoopFigures& f) { return delayMargin(f.margins, a.controlDt); });
  for (size_t i = 0; i < a.implemented.roundingBound.size(); ++i)
    rows.push_back({i == 0 ? "rounding moves" : "", "",
                    std::isfinite(a.implemented.roundingBound[i])
                        ? fmt::format("{} by at most {:.3g} {}", a.states[i],
                                      a.implemented.roundingBound[i], a.units[i])
                        : fmt::format("{}: unbounded (the loop is not stable)", a.states[i])});
  std::vector<size_t> width;
  for (const auto& r : rows)
    for (size_t c = 0; c < r.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], r[c].size());
    }
  for (const auto& r : rows) {
    std::string line = " ";
    for (size_t c = 0; c < r.size(); ++c)
      line += c + 1 < r.size() ? fmt::format(" {:<{}} ", r[c], width[c]) : " " + r[c];
    out += line + "\n";
  }
  return out;
}

} // namespace shiftlaw::sim
