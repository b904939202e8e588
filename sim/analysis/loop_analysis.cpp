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

namespace {

using Json = nlohmann::ordered_json;

/// A number, or null where it is not finite (JSON has no infinity).
Json finite(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json figuresJson(const LoopAnalysis& a, const LoopFigures& f) {
  Json j;
  j["output"] = f.output;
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
  j["neutral_states"] = a.neutral;
  j["command_delay_steps"] = a.delay;
  j["control_period_s"] = a.controlDt;
  j["written"] = figuresJson(a, a.written);
  j["implemented"] = figuresJson(a, a.implemented);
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
  std::vector<std::array<std::string, 3>> rows;
  auto row = [&](std::string what, std::string w, std::string i) {
    rows.push_back({std::move(what), std::move(w), std::move(i)});
  };
  auto verdict = [](const LoopFigures& f) {
    return fmt::format("{:.6f} ({})", f.spectralRadius,
                       f.stable()                                  ? "stable"
                       : f.spectralRadius < 1 + kMarginalTolerance ? "marginal"
                                                                   : "NOT stable");
  };
  row("", "law as written", "as implemented");
  for (size_t k = 0; k < a.actions.size(); ++k)
    row(fmt::format("{} at the point", a.actions[k]), number(a.written.output[k]),
        number(a.implemented.output[k]));
  row("spectral radius", verdict(a.written), verdict(a.implemented));
  row("eigenvalues (largest)", eigenvalueList(a.written, 3), eigenvalueList(a.implemented, 3));
  row("gain margin", gainMargins(a.written.margins), gainMargins(a.implemented.margins));
  row("delay margin", delayMargin(a.written.margins, a.controlDt),
      delayMargin(a.implemented.margins, a.controlDt));
  for (size_t i = 0; i < a.implemented.roundingBound.size(); ++i)
    row(i == 0 ? "rounding moves" : "", "",
        std::isfinite(a.implemented.roundingBound[i])
            ? fmt::format("{} by at most {:.3g} {}", a.states[i], a.implemented.roundingBound[i],
                          a.units[i])
            : fmt::format("{}: unbounded (the loop is not stable)", a.states[i]));
  size_t w0 = 0, w1 = 0;
  for (const auto& r : rows)
    w0 = std::max(w0, r[0].size()), w1 = std::max(w1, r[1].size());
  for (const auto& r : rows)
    out += fmt::format("  {:<{}}  {:<{}}  {}\n", r[0], w0, r[1], w1, r[2]);
  return out;
}

} // namespace shiftlaw::sim
