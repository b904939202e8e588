#include "trainer/sindy/distill.h"

#include "compiler/passes/factor.h"
#include "support/diagnostics.h"
#include "trainer/sindy/columns.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

namespace shiftlaw::sindy {

namespace {

/// The data's range, widened by 10 % and rounded outward to two significant digits.
std::pair<double, double> dataRange(const VectorXd& v) {
  double lo = v.minCoeff(), hi = v.maxCoeff(), pad = 0.1 * std::max(hi - lo, 1e-9);
  auto round = [](double x, bool up) {
    if (x == 0) return 0.0;
    // Two significant digits; dividing by a power of ten prints as short as it reads.
    double per = std::pow(10, 1 - std::floor(std::log10(std::abs(x))));
    return (up ? std::ceil(x * per) : std::floor(x * per)) / per;
  };
  return {round(lo - pad, false), round(hi + pad, true)};
}

/// A short dyadic value (a quantised coefficient, p / 2^k with k <= 24) as its exact decimal
/// expansion (k digits after the point), so it reaches the compiler exactly.
std::string number(double v) {
  mpq_class q(v);
  mpz_class num = q.get_num(), den = q.get_den();
  size_t k = mpz_sizeinbase(den.get_mpz_t(), 2) - 1; // den = 2^k
  if (k == 0) return num.get_str();
  // A fitted (unquantised) value: round-trip digits; the compiler's --coeffs decides the rest.
  if (k > 24) return fmt::format("{:.17g}", v);
  mpz_class five;
  mpz_ui_pow_ui(five.get_mpz_t(), 5, k);
  std::string digits = mpz_class(abs(num) * five).get_str();
  if (digits.size() <= k) digits = std::string(k - digits.size() + 1, '0') + digits;
  std::string out = digits.substr(0, digits.size() - k) + "." + digits.substr(digits.size() - k);
  return (num < 0 ? "-" : "") + out;
}

nlohmann::ordered_json boundsJson(const std::vector<DistillOptions::Bound>& bounds) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& b : bounds)
    out.push_back({{"term", b.term}, {"lo", b.lo}, {"hi", b.hi}});
  return out;
}

/// The saturation-aware fit, target by target (saturation.h): sets the float coefficients
/// (r.coef, r.fit, r.saturation) and, with a quantiser, returns the QAT coefficients, QAT run
/// inside the active-set loop so that the quantised law is the one whose censored loss is
/// minimised.
MatrixXd fitSaturationAware(const DistillOptions& o, const FitOptions& fo, const MatrixXd& theta,
                            const MatrixXd& y, DistillResult& r) {
  const long nf = theta.cols(), nt = y.cols();
  r.coef = MatrixXd::Zero(nt, nf);
  MatrixXd qat = r.coef;
  r.fit = {};
  for (long t = 0; t < nt; ++t) {
    FitOptions one = fo; // this target's constraints only
    if (fo.constraintLhs.rows() > 0) {
      MatrixXd lhs = fo.constraintLhs.middleCols(t * nf, nf);
      std::vector<long> keep;
      for (long k = 0; k < lhs.rows(); ++k)
        if (lhs.row(k).cwiseAbs().sum() > 0) keep.push_back(k);
      one.constraintLhs.resize(static_cast<long>(keep.size()), nf);
      one.constraintRhs.resize(static_cast<long>(keep.size()));
      for (size_t k = 0; k < keep.size(); ++k) {
        one.constraintLhs.row(static_cast<long>(k)) = lhs.row(keep[k]);
        one.constraintRhs(static_cast<long>(k)) = fo.constraintRhs(keep[k]);
      }
    }
    SaturationOptions so;
    std::tie(so.lo, so.hi) = r.targetRanges[static_cast<size_t>(t)];
    so.margin = o.saturationMargin;
    auto floatFit = [&](const MatrixXd& a, const VectorXd& b) -> VectorXd {
      FitResult f = fit(a, b, one);
      r.fit.iterations = f.iterations;
      r.fit.converged = r.fit.converged && f.converged;
      return f.coef.row(0).transpose();
    };
    SaturatedFit floats = fitSaturated(theta, y.col(t), so, floatFit);
    r.coef.row(t) = floats.coef.transpose();
    r.saturation.push_back(floats);
    if (o.quant.enabled()) {
      auto quantFit = [&](const MatrixXd& a, const VectorXd& b) -> VectorXd {
        MatrixXd c = floatFit(a, b).transpose();
        Compressed small = compress(a, b); // QAT's least squares at features x features size
        return qatRefit(small.r, small.qty, c, o.quant).row(0).transpose();
      };
      qat.row(t) = fitSaturated(theta, y.col(t), so, quantFit).coef.transpose();
    }
  }
  return qat;
}

} // namespace

std::string lawText(const Library& library, const MatrixXd& coef,
                    const std::vector<std::string>& targets,
                    const std::vector<std::pair<double, double>>& inputRanges,
                    const std::vector<std::pair<double, double>>& targetRanges,
                    const std::string& comment) {
  std::string out = comment;
  for (size_t i = 0; i < library.inputs().size(); ++i)
    out += fmt::format("input  {} in [{}, {}]\n", library.inputs()[i], inputRanges[i].first,
                       inputRanges[i].second);
  for (size_t t = 0; t < targets.size(); ++t)
    out += fmt::format("output {} in [{}, {}]\n", targets[t], targetRanges[t].first,
                       targetRanges[t].second);
  // "*x*y^2" for a monomial (empty for 1); functions as "sin(2*th)".
  std::vector<std::string> names = library.lawNames();
  auto monomialText = [&](const std::vector<int>& e) {
    std::string mono;
    for (size_t i = 0; i < e.size(); ++i) {
      if (e[i] == 0) continue;
      mono += "*" + names[i];
      if (e[i] > 1) mono += fmt::format("^{}", e[i]);
    }
    return mono;
  };
  // Appends c * body to a sum; an empty body is the constant c.
  auto append = [](std::string& sum, double c, const std::string& body) {
    std::string mag = number(std::abs(c));
    std::string term = body.empty() ? mag : (std::abs(c) == 1 ? body.substr(1) : mag + body);
    sum += sum.empty() ? (c < 0 ? "-" + term : term) : (c < 0 ? " - " : " + ") + term;
  };
  for (size_t t = 0; t < targets.size(); ++t) {
    std::string rhs;
    for (size_t f = 0; f < library.size(); ++f) {
      double c = coef(static_cast<long>(t), static_cast<long>(f));
      if (c == 0) continue;
      const Feature& feat = library.features()[f];
      if (feat.monomial()) {
        append(rhs, c, monomialText(feat.exponents));
        continue;
      }
      // A polynomial feature stays one parenthesised group under its one coefficient, e.g.
      // 0.5*(-sin_th^2 + cos_th^2) for cos(2 th); the compiler expands and tiles it.
      std::string inner;
      for (const Term& term : feat.terms)
        append(inner, term.coefficient, monomialText(term.exponents));
      append(rhs, c, "*(" + inner + ")");
    }
    out += fmt::format("{} = {}\n", targets[t], rhs.empty() ? "0" : rhs);
  }
  return out;
}

std::string mseSummary(const DistillOptions& o, const DistillResult& r) {
  // One law, one pair of figures: a quantised (or refined) law's own, and the float fit's
  // beside them, never the fit's MSE next to the law's held-out one (issue 32).
  if (!o.quant.enabled() && !r.refined)
    return fmt::format("fit MSE {:.6g}, {}", r.mse, heldOutSummary(r, r.testMse));
  return fmt::format(
      "the law as written: fit MSE {:.6g}, {}; the unquantised fit: fit MSE {:.6g}{}",
      r.quantizedMse, heldOutSummary(r, r.quantizedTestMse), r.mse,
      r.noHeldOut.empty() ? fmt::format(", held-out MSE {:.6g}", r.testMse) : "");
}

std::string heldOutSummary(const DistillResult& r, double mse) {
  return r.noHeldOut.empty() ? fmt::format("held-out MSE {:.6g}", mse)
                             : fmt::format("no held-out episodes ({})", r.noHeldOut);
}

std::vector<int> featureMultiplies(const Library& library) {
  std::vector<int> out;
  for (const Feature& f : library.features()) {
    std::set<Monomial> products; // the monomials that need a multiplier
    for (const Term& t : f.terms) {
      Monomial m(t.exponents.begin(), t.exponents.end());
      if (degree(m) >= 2) products.insert(m);
    }
    out.push_back(products.empty() ? 0 : passes::productDagSize(products, library.numVars()));
  }
  return out;
}

namespace {

/// The rows of `m` at `idx`, in that order.
MatrixXd rows(const MatrixXd& m, const std::vector<long>& idx) {
  MatrixXd out(static_cast<long>(idx.size()), m.cols());
  for (size_t k = 0; k < idx.size(); ++k)
    out.row(static_cast<long>(k)) = m.row(idx[k]);
  return out;
}

/// The named columns of the data, in the order named.
MatrixXd pick(const Dataset& data, const std::vector<std::string>& names) {
  MatrixXd m(data.values.rows(), static_cast<long>(names.size()));
  for (size_t i = 0; i < names.size(); ++i)
    m.col(static_cast<long>(i)) = data.values.col(data.column(names[i]));
  return m;
}

/// The rows split by episode: an episode is a run of consecutive rows with one id. The last
/// testFraction of the episodes are held out; K-fold splits the fitting ones.
struct EpisodeSplit {
  std::vector<long> train, test;
  /// The fitting rows' episode ids, a run of equal ids once, in row order.
  std::vector<double> trainEpisodes;
  std::string noHeldOut; ///< why nothing is held out
};

EpisodeSplit splitByEpisode(const Dataset& data, const DistillOptions& o) {
  EpisodeSplit s;
  const long n = data.values.rows(), episodeCol = data.column("episode");
  if (episodeCol < 0 || o.testFraction <= 0) {
    for (long r = 0; r < n; ++r)
      s.train.push_back(r);
    s.noHeldOut = episodeCol < 0 ? "the data has no 'episode' column" : "the test fraction is 0";
    if (episodeCol >= 0)
      for (long r = 0; r < n; ++r)
        if (s.trainEpisodes.empty() || s.trainEpisodes.back() != data.values(r, episodeCol))
          s.trainEpisodes.push_back(data.values(r, episodeCol));
    return s;
  }
  std::vector<double> episodes; // every run's id
  for (long r = 0; r < n; ++r)
    if (episodes.empty() || episodes.back() != data.values(r, episodeCol))
      episodes.push_back(data.values(r, episodeCol));
  std::set<double> held(episodes.end() - static_cast<long>(o.testFraction * episodes.size()),
                        episodes.end());
  for (long r = 0; r < n; ++r) {
    double id = data.values(r, episodeCol);
    if (held.count(id)) {
      s.test.push_back(r);
      continue;
    }
    s.train.push_back(r);
    if (s.trainEpisodes.empty() || s.trainEpisodes.back() != id) s.trainEpisodes.push_back(id);
  }
  if (s.test.empty())
    s.noHeldOut = episodes.size() == 1
                      ? "the data has 1 episode"
                      : fmt::format("the data has {} episodes; a test fraction of {} holds out "
                                    "none of them",
                                    episodes.size(), o.testFraction);
  return s;
}

/// The fit's options with --fix, --bound and the cost weights applied for `library`.
FitOptions constrainedFit(const DistillOptions& o, const Library& library) {
  FitOptions fo = o.fit;
  long nf = static_cast<long>(library.size()), nt = static_cast<long>(o.targets.size());
  std::vector<std::string> names = library.names();
  if (!o.fix.empty()) {
    if (fo.optimizer != "csr3")
      userError(nullptr, {}, "E-usage",
                "--fix pins coefficients through ConstrainedSR3: add --optimizer csr3");
    fo.constraintLhs = MatrixXd::Zero(static_cast<long>(o.fix.size()), nt * nf);
    fo.constraintRhs.resize(static_cast<long>(o.fix.size()));
    for (size_t k = 0; k < o.fix.size(); ++k) {
      auto it = std::find(names.begin(), names.end(), o.fix[k].first);
      if (it == names.end())
        userError(nullptr, {}, "E-usage",
                  fmt::format("--fix: '{}' is not a feature (features: {})", o.fix[k].first,
                              fmt::join(names, ", ")));
      for (long t = 0; t < nt; ++t) // the same pin on every target
        fo.constraintLhs(static_cast<long>(k), t * nf + (it - names.begin())) = nt == 1 ? 1 : 0;
      fo.constraintLhs(static_cast<long>(k), it - names.begin()) = 1;
      fo.constraintRhs(static_cast<long>(k)) = o.fix[k].second;
    }
  }
  if (!o.bounds.empty()) {
    if (fo.optimizer != "csr3")
      userError(nullptr, {}, "E-usage",
                "--bound constrains coefficients through ConstrainedSR3: add --optimizer csr3");
    fo.lowerBounds = MatrixXd::Constant(nt, nf, -std::numeric_limits<double>::infinity());
    fo.upperBounds = MatrixXd::Constant(nt, nf, std::numeric_limits<double>::infinity());
    for (const DistillOptions::Bound& b : o.bounds) {
      if (!(b.lo <= b.hi))
        userError(nullptr, {}, "E-usage",
                  fmt::format("--bound {}={}:{}: the range is empty", b.term, b.lo, b.hi));
      auto it = std::find(names.begin(), names.end(), b.term);
      if (b.term != "*" && it == names.end())
        userError(nullptr, {}, "E-usage",
                  fmt::format("--bound: '{}' is not a feature (features: {})", b.term,
                              fmt::join(names, ", ")));
      long from = b.term == "*" ? 0 : it - names.begin(), to = b.term == "*" ? nf : from + 1;
      fo.lowerBounds.middleCols(from, to - from).setConstant(b.lo);
      fo.upperBounds.middleCols(from, to - from).setConstant(b.hi);
    }
  }
  if (o.costWeight > 0) {
    std::vector<int> cost = featureMultiplies(library);
    fo.featureWeights.resize(static_cast<long>(cost.size()));
    for (size_t f = 0; f < cost.size(); ++f)
      fo.featureWeights(static_cast<long>(f)) = 1 + o.costWeight * cost[f];
  }
  return fo;
}

/// The law's range of each named column: the plant's documented one, else the data's.
std::vector<std::pair<double, double>>
ranges(const DistillOptions& o, const std::vector<std::string>& names, const MatrixXd& values) {
  std::vector<std::pair<double, double>> out;
  for (size_t i = 0; i < names.size(); ++i) {
    auto known = o.env ? sim::signalRange(*o.env, names[i]) : std::nullopt;
    out.push_back(known ? *known : dataRange(values.col(static_cast<long>(i))));
  }
  return out;
}

/// The law's error: with a saturating output, of the saturated prediction.
double lawMse(const DistillOptions& o, const std::vector<std::pair<double, double>>& targetRanges,
              const MatrixXd& theta, const MatrixXd& y, const MatrixXd& coef) {
  MatrixXd p = theta * coef.transpose();
  if (!o.saturationAware) return (p - y).squaredNorm() / static_cast<double>(y.size());
  double sum = 0;
  for (long t = 0; t < y.cols(); ++t)
    sum += saturatedMse(p.col(t), y.col(t), targetRanges[static_cast<size_t>(t)].first,
                        targetRanges[static_cast<size_t>(t)].second);
  return sum / static_cast<double>(y.cols());
}

/// One fit on the rows `x`, `y`: the library (redundant features dropped), the fit's
/// options, the float fit and what the law holds (PTQ or QAT), with the law's
/// `targetRanges`; no refinement. `theta` is the library on `x`; `ptq` and `qat` are set with
/// a quantiser.
struct Fitted {
  FitOptions fo;
  MatrixXd theta, ptq, qat;
};

Fitted fitStudent(const DistillOptions& o, const MatrixXd& x, const MatrixXd& y,
                  std::vector<std::pair<double, double>> targetRanges, DistillResult& r) {
  Fitted s;
  r.library = Library::parse(o.inputs, o.library);
  if (o.dropRedundant) r.library = r.library.withoutRedundant(x);
  s.theta = r.library.evaluate(x);
  s.fo = constrainedFit(o, r.library);
  r.targetRanges = std::move(targetRanges);
  if (o.saturationAware) {
    if (!o.env)
      userError(nullptr, {}, "E-usage", "--saturation-aware needs the action range: give --env");
    s.qat = fitSaturationAware(o, s.fo, s.theta, y, r);
  } else {
    r.fit = fit(s.theta, y, s.fo);
    r.coef = r.fit.coef;
    if (o.quant.enabled()) s.qat = qatRefit(s.theta, y, r.coef, o.quant);
  }
  r.quantized = r.coef;
  if (o.quant.enabled()) {
    s.ptq = quantizeAll(r.coef, o.quant);
    r.quantized = o.qat ? s.qat : s.ptq;
  }
  return s;
}

/// K-fold cross-validation over the fitting episodes (contiguous groups of them): each fold
/// is fitted on the others with the same settings and measured on its own rows.
void crossValidate(const DistillOptions& o, const Dataset& data, const MatrixXd& x,
                   const MatrixXd& y, const EpisodeSplit& split, DistillResult& r) {
  long episodeCol = data.column("episode");
  if (episodeCol < 0)
    userError(nullptr, {}, "E-usage",
              "--folds splits by episode: the data needs an 'episode' column");
  const std::vector<double>& episodes = split.trainEpisodes;
  const size_t n = episodes.size(), k = static_cast<size_t>(o.folds);
  if (n < k)
    userError(nullptr, {}, "E-usage",
              fmt::format("--folds {}: only {} fitting episodes", o.folds, n));
  for (size_t fold = 0; fold < k; ++fold) {
    std::set<double> held(episodes.begin() + static_cast<long>(fold * n / k),
                          episodes.begin() + static_cast<long>((fold + 1) * n / k));
    std::vector<long> in, out;
    for (long row : split.train)
      (held.count(data.values(row, episodeCol)) ? out : in).push_back(row);
    DistillResult f;
    MatrixXd yIn = rows(y, in);
    fitStudent(o, rows(x, in), yIn, ranges(o, o.targets, yIn), f); // ranges of the fold's data
    MatrixXd th = f.library.evaluate(rows(x, out)), yy = rows(y, out);
    r.foldMse.push_back(lawMse(o, r.targetRanges, th, yy, f.coef));
    r.foldQuantizedMse.push_back(lawMse(o, r.targetRanges, th, yy, f.quantized));
  }
}

} // namespace

std::vector<sim::PlantSetup> DistillOptions::scoredPlants() const {
  std::vector<sim::PlantSetup> all{plant};
  all.insert(all.end(), marginPlants.begin(), marginPlants.end());
  return all;
}

namespace {

/// The fit moved to the teacher's behaviour at the operating point (local_gains.h), then
/// quantised post-training.
void matchTarget(const DistillOptions& o, DistillResult& r) {
  const LocalTarget& t = *o.localTarget;
  if (static_cast<size_t>(r.coef.rows()) != t.output.size() || t.gain.rows() != r.coef.rows())
    userError(nullptr, {}, "E-usage",
              fmt::format("the local target has {} outputs; the student has {}", t.output.size(),
                          r.coef.rows()));
  std::vector<double> scales;
  for (const Feature& f : r.library.features())
    scales.push_back(featureScale(f, r.inputRanges));
  r.localFitted = localBehaviour(r.library, r.coef, t.map);
  r.coef = matchLocalBehaviour(r.library, r.coef, t, scales);
  r.quantized = o.quant.enabled() ? quantizeAll(r.coef, o.quant) : r.coef;
}

/// The closed-loop refinement of the fitted support (refine.h); what the law holds after.
void refine(const DistillOptions& o, DistillResult& r) {
  if (!o.env) userError(nullptr, {}, "E-usage", "--refine-seeds tunes in closed loop: give --env");
  RefineOptions ro;
  ro.env = *o.env;
  ro.plants = o.scoredPlants();
  ro.seeds = o.refineSeeds;
  ro.stability = o.stability;
  if (o.population.enabled()) {
    ro.population = std::make_shared<const sim::PopulationModel>(*o.env, o.population);
    ro.populationCost = o.population.cost;
  }
  ro.chatterWeight = o.chatterWeight;
  ro.globalEvaluations = o.refineEvaluations;
  ro.quant = o.quant;
  ro.qat = o.qat;
  ro.threads = o.threads;
  r.refined = refineClosedLoop(r.library, r.coef, r.inputRanges, r.targetRanges, ro);
  r.quantized = r.refined->coef;
}

/// The .law's first line: where the student came from and how well it fits.
std::string lawComment(const DistillOptions& o, const FitOptions& fo, const DistillResult& r) {
  return fmt::format(
      "# Distilled by shiftlaw distill from {}: library {}, {} (threshold {}, alpha {}), quant "
      "{}{}{}; {} terms, {}.\n",
      o.data.empty() ? std::string("data in memory") : o.data, o.library, fo.optimizer,
      fo.threshold, fo.alphaValue(), o.quant.spelling(), o.qat ? " (QAT)" : "",
      std::string(o.saturationAware ? ", saturation-aware" : "") +
          (r.refined ? fmt::format(", refined in closed loop on seeds {}..{} ({:.1f} -> {:.1f})",
                                   o.refineSeeds.front(), o.refineSeeds.back(), r.refined->before,
                                   r.refined->after)
                     : ""),
      r.nonzeros, mseSummary(o, r));
}

/// The JSON record (--json): features, coefficients, fit statistics and parameters.
nlohmann::ordered_json record(const DistillOptions& o, const FitOptions& fo,
                              const DistillResult& r) {
  nlohmann::ordered_json j;
  j["features"] = r.library.names();
  j["targets"] = o.targets;
  auto matrix = [](const MatrixXd& m) {
    std::vector<std::vector<double>> out(static_cast<size_t>(m.rows()));
    for (long t = 0; t < m.rows(); ++t)
      for (long f = 0; f < m.cols(); ++f)
        out[static_cast<size_t>(t)].push_back(m(t, f));
    return out;
  };
  j["coefficients"] = matrix(r.quantized);
  j["float_coefficients"] = matrix(r.coef);
  j["iterations"] = r.fit.iterations;
  j["converged"] = r.fit.converged;
  j["mse"] = r.mse;
  // Nothing held out: null, not a 0 that reads as a perfect fit.
  auto heldOut = [&](double v) {
    return r.noHeldOut.empty() ? nlohmann::ordered_json(v) : nullptr;
  };
  j["test_mse"] = heldOut(r.testMse);
  if (o.quant.enabled()) {
    j["ptq_mse"] = r.ptqMse;
    j["qat_mse"] = r.qatMse;
    j["quantized_test_mse"] = heldOut(r.quantizedTestMse);
  }
  j["nonzeros"] = r.nonzeros;
  if (!r.foldMse.empty()) {
    auto average = [](const std::vector<double>& v) {
      double sum = 0;
      for (double e : v)
        sum += e;
      return sum / static_cast<double>(v.size());
    };
    j["cross_validation"] = {{"folds", o.folds},
                             {"test_mse", r.foldMse},
                             {"quantized_test_mse", r.foldQuantizedMse},
                             {"mean_test_mse", average(r.foldMse)},
                             {"mean_quantized_test_mse", average(r.foldQuantizedMse)}};
  }
  if (r.refined) {
    j["refined"] = {{"seeds", fmt::format("{}..{}", o.refineSeeds.front(), o.refineSeeds.back())},
                    {"evaluations", r.refined->evaluations},
                    {"return_before", r.refined->before},
                    {"return_float", r.refined->afterFloat},
                    {"return_after", r.refined->after}};
  }
  if (o.localTarget) {
    // Per output: its value and gain at the point, wanted (the teacher's), fitted and the law's.
    const LocalTarget& t = *o.localTarget;
    auto behaviour = [&](const MatrixXd& m, long row) {
      nlohmann::ordered_json b;
      b["output"] = m(row, 0);
      for (size_t s = 0; s < t.map.states.size(); ++s)
        b["d/d " + t.map.states[s]] = m(row, static_cast<long>(s) + 1);
      return b;
    };
    MatrixXd want(t.gain.rows(), 1 + t.gain.cols());
    for (long k = 0; k < t.gain.rows(); ++k) {
      want(k, 0) = t.output[static_cast<size_t>(k)];
      want.row(k).tail(t.gain.cols()) = t.gain.row(k);
    }
    nlohmann::ordered_json local = nlohmann::ordered_json::object();
    for (long k = 0; k < want.rows(); ++k)
      local[o.targets[static_cast<size_t>(k)]] = {{"point", t.map.point.name},
                                                  {"target", behaviour(want, k)},
                                                  {"fitted", behaviour(r.localFitted, k)},
                                                  {"law", behaviour(r.localLaw, k)}};
    j["local_target"] = local;
  }
  if (o.saturationAware) {
    nlohmann::ordered_json sat = nlohmann::ordered_json::array();
    for (const SaturatedFit& f : r.saturation)
      sat.push_back({{"rounds", f.rounds},
                     {"converged", f.converged},
                     {"active_rows", f.activeRows},
                     {"censored_loss", f.loss}});
    j["saturation"] = sat;
  }
  j["samples"] = {{"fit", r.fitRows}, {"test", r.testRows}};
  j["parameters"] = {{"library", o.library},
                     {"optimizer", fo.optimizer},
                     {"threshold", fo.threshold},
                     {"alpha", fo.alphaValue()},
                     {"nu", fo.nu},
                     {"thresholder", fo.thresholder},
                     {"normalize_columns", fo.normalizeColumns},
                     {"unbias", fo.unbias},
                     {"quant", o.quant.spelling()},
                     {"drop_redundant", o.dropRedundant},
                     {"bounds", boundsJson(o.bounds)},
                     {"folds", o.folds},
                     {"cost_weight", o.costWeight},
                     {"saturation_aware", o.saturationAware},
                     {"saturation_margin", o.saturationMargin},
                     {"qat", o.qat}};
  return j;
}

} // namespace

std::string DistillResult::json() const {
  return record.dump(2) + "\n";
}

DistillResult distill(const DistillOptions& o) {
  std::optional<Dataset> read;
  if (!o.dataset) read = readCsv(o.data);
  const Dataset& data = o.dataset ? *o.dataset : *read;
  checkColumns(data, o.data, o.inputs, o.targets, o.env);
  if (!(o.testFraction >= 0 && o.testFraction < 1))
    userError(nullptr, {}, "E-usage",
              fmt::format("distill: test fraction {} is not in [0, 1)", o.testFraction));
  MatrixXd x = pick(data, o.inputs), y = pick(data, o.targets);
  EpisodeSplit split = splitByEpisode(data, o);
  // Episode ids that recur in separate runs of rows can hold out every row.
  if (split.train.empty())
    userError(nullptr, {}, "E-data",
              data.values.rows() == 0
                  ? fmt::format("distill: {}: no data rows", o.data)
                  : fmt::format("distill: {}: the held-out episodes leave no rows to fit (does "
                                "an episode id recur after other episodes?)",
                                o.data));

  DistillResult r;
  MatrixXd yTrain = rows(y, split.train);
  // The law's output ranges come from every row, held-out ones too.
  Fitted fitted = fitStudent(o, rows(x, split.train), yTrain, ranges(o, o.targets, y), r);
  auto mse = [&](const MatrixXd& theta, const MatrixXd& yy, const MatrixXd& c) {
    return lawMse(o, r.targetRanges, theta, yy, c);
  };
  if (o.quant.enabled()) {
    r.ptqMse = mse(fitted.theta, yTrain, fitted.ptq);
    r.qatMse = mse(fitted.theta, yTrain, fitted.qat);
  }
  r.mse = mse(fitted.theta, yTrain, r.coef);
  if (o.folds > 1) crossValidate(o, data, x, y, split, r);
  r.inputRanges = ranges(o, o.inputs, x);
  if (o.localTarget) matchTarget(o, r);
  if (!o.refineSeeds.empty()) refine(o, r);
  if (o.localTarget) r.localLaw = localBehaviour(r.library, r.quantized, o.localTarget->map);
  r.quantizedMse = mse(fitted.theta, yTrain, r.quantized);
  for (long t = 0; t < r.quantized.rows(); ++t)
    for (long f = 0; f < r.quantized.cols(); ++f)
      r.nonzeros += r.quantized(t, f) != 0;
  if (!split.test.empty()) {
    MatrixXd thTest = r.library.evaluate(rows(x, split.test)), yTest = rows(y, split.test);
    r.testMse = mse(thTest, yTest, r.coef);
    r.quantizedTestMse = mse(thTest, yTest, r.quantized);
  }
  r.noHeldOut = split.noHeldOut;
  r.fitRows = split.train.size();
  r.testRows = split.test.size();
  r.lawText = lawText(r.library, r.quantized, o.targets, r.inputRanges, r.targetRanges,
                      lawComment(o, fitted.fo, r));
  r.record = record(o, fitted.fo, r);
  return r;
}

} // namespace shiftlaw::sindy
