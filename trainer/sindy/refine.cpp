#include "trainer/sindy/refine.h"

#include "sim/controllers.h"
#include "sim/episode.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

namespace shiftlaw::sindy {

using Eigen::MatrixXd;

sim::FloatLaw studentLaw(const Library& library, const MatrixXd& coef,
                         const std::vector<std::pair<double, double>>& inputRanges,
                         const std::vector<std::pair<double, double>>& targetRanges) {
  std::vector<sim::FloatPolynomial> outputs;
  for (long t = 0; t < coef.rows(); ++t) {
    sim::FloatPolynomial p;
    std::tie(p.lo, p.hi) = targetRanges[static_cast<size_t>(t)];
    for (const Term& term : expand(library, coef.row(t).transpose()))
      p.terms.push_back({term.coefficient, term.exponents});
    outputs.push_back(std::move(p));
  }
  sim::FloatLaw law(std::move(outputs), inputRanges);
  std::vector<sim::FloatLaw::FloatFunction> functions;
  for (const FunctionVar& f : library.functions()) {
    std::vector<int> e(library.numVars(), 0);
    e[f.input] = 1;
    functions.push_back({f.function, {{f.scale, e}}});
  }
  law.setFunctions(std::move(functions));
  return law;
}

double polynomialScore(sim::EnvId env, const Library& library, const MatrixXd& coef,
                       const std::vector<std::pair<double, double>>& inputRanges,
                       const std::vector<std::pair<double, double>>& targetRanges,
                       const std::vector<uint64_t>& seeds, unsigned threads,
                       const std::vector<sim::PlantSetup>& plants, double chatterWeight) {
  const sim::FloatLaw law = studentLaw(library, coef, inputRanges, targetRanges);
  return sim::meanScore(
      env, plants, [&] { return std::make_unique<sim::FloatLaw>(law); }, seeds, threads,
      chatterWeight);
}

double featureScale(const Feature& f, const std::vector<std::pair<double, double>>& ranges) {
  double s = 0; // a bound on |feature| over the box
  for (const Term& t : f.terms) {
    double m = std::abs(t.coefficient);
    for (size_t i = 0; i < t.exponents.size() && i < ranges.size(); ++i) // |functions| <= 1
      m *=
          std::pow(std::max(std::abs(ranges[i].first), std::abs(ranges[i].second)), t.exponents[i]);
    s += m;
  }
  return s > 0 ? s : 1;
}

namespace {

/// The score of a law the gate let through: simulated, less the population's penalty.
double populationScore(const Library& library, const MatrixXd& coef,
                       const std::vector<std::pair<double, double>>& inputRanges,
                       const std::vector<std::pair<double, double>>& targetRanges,
                       const RefineOptions& o) {
  double score = polynomialScore(o.env, library, coef, inputRanges, targetRanges, o.seeds,
                                 o.threads, o.plants, o.chatterWeight);
  if (!o.population) return score;
  return score -
         o.population->judge(studentLaw(library, coef, inputRanges, targetRanges), o.threads)
             .penalty(o.populationCost);
}

} // namespace

double gatedScore(const Library& library, const MatrixXd& coef,
                  const std::vector<std::pair<double, double>>& inputRanges,
                  const std::vector<std::pair<double, double>>& targetRanges,
                  const RefineOptions& o) {
  if (o.stability.enabled()) {
    sim::StabilityVerdict v = sim::checkStability(
        o.env, o.plants.front(), studentLaw(library, coef, inputRanges, targetRanges), o.stability);
    if (!v.pass) return kUnstableScore - 1000 * v.excess;
  }
  return populationScore(library, coef, inputRanges, targetRanges, o);
}

namespace {

/// The coefficients NLopt moves, each scaled by its feature's largest magnitude on the input
/// box (so a unit step changes the action by about as much for every term).
struct Free {
  std::vector<std::pair<long, long>> where; ///< (target, feature)
  std::vector<double> scale;
};

struct Objective {
  const Library& library;
  MatrixXd coef;
  const Free& free;
  const std::vector<std::pair<double, double>>& inputRanges;
  const std::vector<std::pair<double, double>>& targetRanges;
  const RefineOptions& o;
  double reach; ///< |coefficient| bound, times each feature's scale
  int evaluations = 0;

  void apply(const std::vector<double>& x) {
    for (size_t k = 0; k < x.size(); ++k)
      coef(free.where[k].first, free.where[k].second) = x[k] / free.scale[k];
  }
  double value(const std::vector<double>& x) {
    apply(x);
    ++evaluations;
    return gatedScore(library, coef, inputRanges, targetRanges, o);
  }
};

/// Maximises the return over the free coefficients, in place. A global phase (NLopt's
/// controlled random search, CRS2 with local mutation, inside the coefficient box) finds the
/// basin, which matters: a bang-bang swing-up needs gains far from what action-matching
/// gives, and a local method started there stalls at a poor optimum. A local phase (Subplex)
/// polishes it. `known` is the start's return when the caller has it. Returns the best mean
/// return.
double tune(Objective& obj, int globalBudget, int localBudget, std::optional<double> known) {
  const Free& free = obj.free;
  std::vector<double> x, lo, hi;
  bool moved = false; // by the clamp into the box
  for (size_t k = 0; k < free.where.size(); ++k) {
    double v = obj.coef(free.where[k].first, free.where[k].second) * free.scale[k];
    lo.push_back(-obj.reach * free.scale[k]);
    hi.push_back(obj.reach * free.scale[k]);
    x.push_back(std::clamp(v, lo[k], hi[k]));
    moved |= x[k] != v;
  }
  obj.apply(x);
  double best = known && !moved
                    ? *known
                    : gatedScore(obj.library, obj.coef, obj.inputRanges, obj.targetRanges, obj.o);
  if (x.empty()) return best;
  auto run = [&](nlopt::algorithm algorithm, int budget, const std::vector<double>& step) {
    if (budget <= 0) return;
    nlopt::opt opt(algorithm, static_cast<unsigned>(x.size()));
    opt.set_max_objective([](const std::vector<double>& v, std::vector<double>&,
                             void* data) { return static_cast<Objective*>(data)->value(v); },
                          &obj);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    if (!step.empty()) opt.set_initial_step(step);
    opt.set_maxeval(budget);
    std::vector<double> trial = x;
    double value = -std::numeric_limits<double>::infinity();
    try {
      opt.optimize(trial, value);
    } catch (const nlopt::roundoff_limited&) {
    }
    if (value > best) best = value, x = trial;
  };
  // CRS2's random population comes from NLopt's generator: seed it for reproducibility.
  nlopt::srand(obj.o.rngSeed);
  run(nlopt::GN_CRS2_LM, globalBudget, {});
  std::vector<double> step;
  for (double v : x)
    step.push_back(std::max(0.1 * std::abs(v), 0.05)); // actions are O(1)
  run(nlopt::LN_SBPLX, localBudget, step);
  obj.apply(x);
  return best;
}

} // namespace

RefineResult refineClosedLoop(const Library& library, const MatrixXd& coef,
                              const std::vector<std::pair<double, double>>& inputRanges,
                              const std::vector<std::pair<double, double>>& targetRanges,
                              const RefineOptions& o) {
  Free free;
  for (long t = 0; t < coef.rows(); ++t)
    for (long f = 0; f < coef.cols(); ++f)
      if (coef(t, f) != 0) {
        free.where.push_back({t, f});
        free.scale.push_back(featureScale(library.features()[static_cast<size_t>(f)], inputRanges));
      }
  RefineResult r;
  // Stay where the quantiser can follow (SBQ saturates at its largest value).
  double reach = o.bound > 0 ? o.bound : 128.0;
  if (o.quant.enabled()) reach = o.bound > 0 ? std::min(o.bound, o.quant(1e12)) : o.quant(1e12);
  Objective obj{library, coef, free, inputRanges, targetRanges, o, reach};
  r.before = populationScore(library, coef, inputRanges, targetRanges, o);
  // An unstable start must not stand as the best so far: let tune() score it through the gate.
  std::optional<double> known;
  if (!o.stability.enabled()) known = r.before;
  r.afterFloat = tune(obj, o.globalEvaluations, o.localEvaluations, known);
  r.after = r.afterFloat;
  if (o.quant.enabled() && !o.qat) { // post-training: round the refined coefficients
    obj.coef = quantizeAll(obj.coef, o.quant);
    r.after = populationScore(library, obj.coef, inputRanges, targetRanges, o);
  } else if (o.quant.enabled()) {
    // Closed-loop QAT: freeze the largest (scaled) coefficient at its quantised value, retune
    // the rest, repeat.
    int perFreeze = o.evaluationsPerFreeze > 0
                        ? o.evaluationsPerFreeze
                        : std::max(20, o.localEvaluations / std::max<int>(1, free.where.size()));
    Free left = free;
    while (!left.where.empty()) {
      size_t pick = 0;
      double largest = -1;
      for (size_t k = 0; k < left.where.size(); ++k) {
        double v = std::abs(obj.coef(left.where[k].first, left.where[k].second)) * left.scale[k];
        if (v > largest) largest = v, pick = k;
      }
      auto [t, f] = left.where[pick];
      // Its nearest quantised value need not be the best one in closed loop: try the grid
      // values around it too (the others stay where they are) and keep the best.
      double c = obj.coef(t, f), bestValue = o.quant(c), bestReturn = -1e300;
      std::set<double> tried;
      for (double nudge : {0.0, -0.05, 0.05, -0.15, 0.15}) {
        double v = o.quant(c * (1 + nudge));
        if (!tried.insert(v).second) continue;
        obj.coef(t, f) = v;
        double ret = gatedScore(library, obj.coef, inputRanges, targetRanges, o);
        ++obj.evaluations;
        if (ret > bestReturn) bestReturn = ret, bestValue = v;
      }
      obj.coef(t, f) = bestValue;
      left.where.erase(left.where.begin() + static_cast<long>(pick));
      left.scale.erase(left.scale.begin() + static_cast<long>(pick));
      Objective next{library, obj.coef, left, inputRanges, targetRanges, o, reach};
      r.after = tune(next, 0, perFreeze, bestReturn);
      obj.coef = next.coef;
      obj.evaluations += next.evaluations;
    }
  }
  r.coef = obj.coef;
  r.evaluations = obj.evaluations;
  return r;
}

} // namespace shiftlaw::sindy
