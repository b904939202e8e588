// The thesis stage (preset thesis): the seed thesis's Tables 3, 5 and 6, once by its own method
// and once by the corrected one, from the same trained grid.
//
// Its method (../shared/reference/seed-pipeline.md):
//   Table 3  each algorithm's best run and then the teacher, by the mean of 10 episodes;
//   Table 5  eight variants (degree-5 polynomial or (A+B)*C+D library, STLSQ or ConstrainedSR3,
//            without or with "QAT"), each the lowest fit MSE over its Table 4 grid, fitted on
//            the normalised observations with no held-out episodes; PTQ-MSE rounds that fit to
//            SBQ. Its QAT never ran, so its QAT rows are its PTQ rows;
//   Table 6  the teacher and each variant, unquantised, over 10 rollouts.
// The corrected method: the teacher by 200 selection episodes (the train stage's), the fit on
// the raw observations the hardware sees with episodes held out, QAT that runs, each variant's
// pick by the closed-loop return of its quantised law in bit-exact fixed point on the ranking
// seeds, and Table 6 over the report seeds in fixed point (the RTL's numbers, which the cosim
// stage proves equal for the student it co-simulates).
//
// ConstrainedSR3's Table 4 "constraint" is read as a bound on every coefficient's magnitude and
// its alpha as the l0 penalty (the thesis does not say more; docs/tutorial.md).
#include "compiler/driver/compile.h"
#include "pipeline/stage_results.h"
#include "pipeline/stages.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/rollout.h"
#include "trainer/sindy/dataset.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/optimizers.h"
#include "trainer/sindy/quantize.h"
#include "trainer/sindy/search.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;
using Eigen::MatrixXd;

namespace {

/// One of Table 5's rows: a library, an optimizer, with or without QAT.
struct Variant {
  std::string library, optimizer;
  bool qat = false;
  /// The thesis's name: poly_regular_STLSQ, hw_hardware_ConstrainedSR3, ...
  std::string name() const {
    return fmt::format("{}_{}_{}", library.rfind("poly", 0) == 0 ? "poly" : "hw",
                       qat ? "hardware" : "regular",
                       optimizer == "csr3" ? "ConstrainedSR3" : "STLSQ");
  }
};

std::vector<Variant> variants(const Recipe& r) {
  std::vector<Variant> v;
  for (const std::string& lib : r.thesisLibraries)
    for (bool qat : {false, true})
      for (const char* opt : {"stlsq", "csr3"})
        v.push_back({lib, opt, qat});
  return v;
}

/// The variant's Table 4 grid. ConstrainedSR3: alpha is its l0 penalty and the constraint bounds
/// every coefficient.
std::vector<sindy::Candidate> gridOf(const Recipe& r, const Variant& v) {
  std::vector<sindy::Candidate> out;
  for (double a : r.thesisAlphas) {
    auto add = [&](double threshold, double bound) {
      sindy::Candidate c;
      c.library = v.library, c.optimizer = v.optimizer, c.qat = v.qat;
      c.threshold = threshold, c.alpha = a, c.bound = bound;
      out.push_back(c);
    };
    if (v.optimizer == "csr3")
      for (double b : r.thesisBounds)
        add(a, b);
    else
      for (double t : r.thesisThresholds)
        add(t, 0);
  }
  return out;
}

std::string paramsText(const sindy::Candidate& c) {
  return c.optimizer == "csr3"
             ? fmt::format("max = {:.3g}, alpha = {:.3g}", c.bound, c.alpha)
             : fmt::format("thresh = {:.3g}, alpha = {:.3g}", c.threshold, c.alpha);
}

Facts number(double v) {
  return std::isfinite(v) ? Facts(v) : Facts();
}

/// Returns and raw observation trajectories of one controller over `seeds`.
struct Rollouts {
  std::vector<sim::EpisodeRecord> episodes;
  std::vector<std::vector<float>> states;
  int obsSize = 0;
};

template <typename MakePolicy>
Rollouts rollouts(const Recipe& r, const std::vector<uint64_t>& seeds, MakePolicy&& make) {
  Rollouts out;
  sim::withPlant(r.env, r.plant, [&](auto prototype) {
    auto policy = make();
    for (uint64_t seed : seeds) {
      sim::TrajectoryLog log;
      out.episodes.push_back(sim::runEpisode(prototype, *policy, seed, &log));
      out.states.push_back(std::move(log.obs));
      out.obsSize = log.obsSize;
    }
    return 0;
  });
  return out;
}

/// Table 6's "Avg. MSE (States)": per episode, the mean squared difference of the observations
/// from the teacher's on the same seed (over the steps both ran), then mean and std over seeds.
std::pair<double, double> stateMse(const Rollouts& student, const Rollouts& teacher) {
  std::vector<double> per;
  for (size_t e = 0; e < student.states.size(); ++e) {
    const auto &s = student.states[e], &t = teacher.states[e];
    size_t n = std::min(s.size(), t.size());
    double sum = 0;
    for (size_t i = 0; i < n; ++i)
      sum += (double(s[i]) - t[i]) * (double(s[i]) - t[i]);
    per.push_back(n ? sum / static_cast<double>(n) : 0);
  }
  double mean = 0, var = 0;
  for (double v : per)
    mean += v / static_cast<double>(per.size());
  for (double v : per)
    var += (v - mean) * (v - mean) / static_cast<double>(per.size());
  return {mean, std::sqrt(var)};
}

Facts rowOf(const std::string& policy, const Rollouts& run, const Rollouts* teacher) {
  sim::Summary s = sim::summarize(run.episodes);
  Facts j;
  j["policy"] = policy;
  j["mean"] = number(s.mean);
  j["std"] = number(s.std);
  if (teacher) {
    auto [m, sd] = stateMse(run, *teacher);
    j["state_mse"] = number(m);
    j["state_mse_std"] = number(sd);
  }
  return j;
}

/// The thesis's student: the fitted model on the teacher's normalised observations, in double,
/// unquantised (its closed-loop comparison ran the unquantised models).
class NormalizedModel {
public:
  NormalizedModel(const rl::Policy& teacher, const sindy::Library& library, MatrixXd coef)
      : teacher_(teacher), library_(library), coef_(std::move(coef)),
        x_(1, static_cast<long>(library.inputs().size())) {}
  void act(const float* obs, double* action) {
    std::vector<float> n(static_cast<size_t>(teacher_.obsSize));
    teacher_.normalizedObservation(obs, n.data());
    for (long i = 0; i < x_.cols(); ++i)
      x_(0, i) = n[static_cast<size_t>(i)];
    Eigen::VectorXd u = coef_ * library_.evaluate(x_).row(0).transpose();
    for (long k = 0; k < u.size(); ++k)
      action[k] = std::isfinite(u(k)) ? std::clamp(u(k), -1e6, 1e6) : 0.0;
  }

private:
  const rl::Policy& teacher_;
  const sindy::Library& library_;
  MatrixXd coef_;
  MatrixXd x_;
};

struct ThesisFit {
  sindy::Candidate best; ///< lowest MSE
  MatrixXd coef;
  double ptqMse = 0;
  int nonzeros = 0;
  int points = 0, failed = 0;
  std::string firstFailure;
};

double mseOf(const MatrixXd& theta, const MatrixXd& y, const MatrixXd& coef) {
  return (theta * coef.transpose() - y).squaredNorm() / static_cast<double>(y.size());
}

/// Algorithm 2 for one variant: every grid point fitted on all rows, the lowest MSE kept.
ThesisFit thesisFit(const Recipe& r, const Variant& v, const MatrixXd& theta, const MatrixXd& y,
                    const Quantizer& q, const std::function<void()>& tick) {
  ThesisFit out;
  out.best.mse = std::numeric_limits<double>::infinity();
  for (const sindy::Candidate& c : gridOf(r, v)) {
    ++out.points;
    sindy::FitOptions fo;
    fo.optimizer = c.optimizer, fo.threshold = c.threshold, fo.alpha = c.alpha;
    if (c.bound > 0) {
      fo.lowerBounds = MatrixXd::Constant(y.cols(), theta.cols(), -c.bound);
      fo.upperBounds = MatrixXd::Constant(y.cols(), theta.cols(), c.bound);
    }
    try {
      MatrixXd coef = sindy::fit(theta, y, fo).coef;
      double mse = mseOf(theta, y, coef);
      if (std::isfinite(mse) && mse < out.best.mse) {
        out.best = c, out.best.mse = mse, out.coef = coef;
      }
    } catch (const std::exception& e) {
      // A point the solver cannot fit: Algorithm 2 passes over it.
      if (out.failed++ == 0) out.firstFailure = e.what();
    }
    tick();
  }
  if (out.coef.size() == 0) return out;
  out.ptqMse = mseOf(theta, y, sindy::quantizeAll(out.coef, q));
  out.nonzeros = static_cast<int>((out.coef.array() != 0).count());
  return out;
}

/// The rows of rollout.csv (`columns`) as a matrix.
MatrixXd columnsOf(const sindy::Dataset& d, const std::vector<std::string>& columns,
                   const std::string& file) {
  MatrixXd m(d.values.rows(), static_cast<long>(columns.size()));
  for (size_t i = 0; i < columns.size(); ++i) {
    long k = d.column(columns[i]);
    if (k < 0) throw CheckFailed(fmt::format("thesis: {} has no column '{}'", file, columns[i]));
    m.col(static_cast<long>(i)) = d.values.col(k);
  }
  return m;
}

struct TeacherPick {
  std::string run;
  Facts table = Facts::array();
};

/// Table 3 by the thesis's method: every run on the 10 trial episodes; per algorithm the best,
/// then the best of those.
TeacherPick thesisTeacher(const StageContext& c, const TrainResult& results) {
  const Recipe& r = c.recipe;
  rl::EnvOptions eo;
  eo.shapeReward = r.shapeReward, eo.plant = r.plant;
  std::map<std::string, std::pair<std::string, sim::Summary>> best;
  std::map<std::string, sim::Summary> report;
  for (const TrainResult::Run& run : results.runs) {
    if (run.diverged) continue;
    const std::string &name = run.name, &algo = run.algo;
    rl::Policy p = rl::Policy::load(c.input("train", "runs/" + name));
    sim::Summary s =
        sim::summarize(rl::evaluatePolicy(p, r.thesisTeacherTrials.seeds(), eo, c.threads));
    auto it = best.find(algo);
    if (it == best.end() || s.mean > it->second.second.mean) best[algo] = {name, s};
  }
  TeacherPick pick;
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& [algo, ns] : best) {
    rl::Policy p = rl::Policy::load(c.input("train", "runs/" + ns.first));
    sim::Summary all = sim::summarize(rl::evaluatePolicy(p, r.reportSeeds.seeds(), eo, c.threads));
    pick.table.push_back({{"algo", algo},
                          {"run", ns.first},
                          {"mean", ns.second.mean},
                          {"std", ns.second.std},
                          {"report_mean", all.mean},
                          {"report_std", all.std}});
    if (ns.second.mean > top) top = ns.second.mean, pick.run = ns.first;
  }
  return pick;
}

/// Table 3 by the corrected method, from the train stage's results.
Facts correctedTeacherTable(const TrainResult& results) {
  Facts t = Facts::array();
  for (const TrainResult::Best& b : results.bestPerAlgo)
    t.push_back({{"algo", b.algo},
                 {"run", b.run},
                 {"mean", b.selectMean},
                 {"std", results.run(b.run).selectStd.value_or(0.0)},
                 {"report_mean", b.reportMean},
                 {"report_std", b.reportStd}});
  return t;
}

} // namespace

Facts runThesis(const StageContext& c) {
  const Recipe& r = c.recipe;
  Facts doc;
  doc["tables"] = r.thesisTables;
  fs::path out(c.work);
  if (!r.thesisTables) {
    writeFileAtomic((out / "thesis.json").string(), doc.dump(2) + "\n");
    Facts f;
    f["tables"] = false;
    return f;
  }
  auto results = readStageResult<TrainResult>(c.input("train", "results.json"));
  std::vector<Variant> vs = variants(r);
  Quantizer q = Quantizer::parse(r.thesisQuant, Quantizer::Flag::Quant);
  size_t fitsPerLibrary = 0;
  for (const Variant& v : vs)
    if (!v.qat) fitsPerLibrary += gridOf(r, v).size();
  size_t searches = 0;
  for (const Variant& v : vs)
    searches += gridOf(r, v).size();
  double done = 0, total = static_cast<double>(fitsPerLibrary + searches + 2 * (vs.size() + 1));
  auto tick = [&](const std::string& what) {
    if (c.progress) c.progress(++done, total, what);
  };

  // Table 3, both ways.
  TeacherPick thesisPick = thesisTeacher(c, results);
  std::string correctedRun = results.teacher;
  doc["table3"] = {{"trials", r.thesisTeacherTrials.text()},
                   {"thesis", thesisPick.table},
                   {"thesis_teacher", thesisPick.run},
                   {"select_seeds", results.selectSeeds},
                   {"corrected", correctedTeacherTable(results)},
                   {"corrected_teacher", correctedRun},
                   {"report_seeds", r.reportSeeds.text()}};
  rl::Policy thesisTeacher = rl::Policy::load(c.input("train", "runs/" + thesisPick.run));
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));

  // The thesis's data: its own teacher's episodes (the rollout stage's when it is the same run).
  std::string thesisData = c.input("rollout", "rollout.csv");
  if (thesisPick.run != correctedRun) {
    rl::RolloutOptions ro;
    ro.episodes = r.rolloutEpisodes, ro.firstSeed = r.rolloutFirstSeed, ro.plant = r.plant;
    thesisData = (out / "thesis_rollout.csv").string();
    writeFileAtomic(thesisData, rl::recordRollout(thesisTeacher, ro).csv);
  }
  std::vector<std::string> inputs = sim::observationNames(r.env), normalized;
  for (const std::string& name : inputs)
    normalized.push_back("norm_" + name);
  std::vector<std::string> targets = sim::actionNames(r.env);
  sindy::Dataset data = sindy::readCsv(thesisData);
  MatrixXd x = columnsOf(data, normalized, thesisData), y = columnsOf(data, targets, thesisData);

  // Table 5 by its method: one fit per grid point and library (its QAT rows are the same fits).
  Facts table5 = Facts::array(), table6 = Facts::array();
  std::vector<uint64_t> trials = r.thesisTrials.seeds();
  Rollouts thesisTeacherRuns = rollouts(r, trials, [&] {
    return std::make_unique<rl::PolicyController>(rl::PolicyController{&thesisTeacher});
  });
  table6.push_back(rowOf(fmt::format("RL ({})", thesisTeacher.algo), thesisTeacherRuns, nullptr));
  tick("Table 6: the thesis's teacher");
  std::map<std::string, sindy::Library> libraries;
  std::map<std::string, ThesisFit> fits;
  for (const Variant& v : vs) {
    if (!libraries.count(v.library))
      libraries.emplace(v.library, sindy::Library::parse(normalized, v.library));
    const sindy::Library& lib = libraries.at(v.library);
    Variant regular = v;
    regular.qat = false;
    std::string key = regular.name();
    if (!fits.count(key)) {
      MatrixXd theta = lib.evaluate(x);
      fits[key] = thesisFit(r, regular, theta, y, q, [&] { tick("Table 5: " + key); });
    }
    const ThesisFit& f = fits.at(key);
    Facts row{{"variant", v.name()},
              {"library", v.library},
              {"optimizer", v.optimizer},
              {"qat", v.qat},
              {"qat_ran", false},
              {"features", lib.size()},
              {"points", f.points},
              {"failed", f.failed},
              {"mse", number(f.best.mse)},
              {"ptq_mse", number(f.ptqMse)},
              {"nonzeros", f.nonzeros},
              {"params", paramsText(f.best)},
              {"first_failure", f.firstFailure}};
    table5.push_back(row);
    if (f.coef.size() == 0) {
      table6.push_back(
          {{"policy", v.name()}, {"mean", Facts()}, {"error", "no grid point fitted"}});
    } else {
      Rollouts run = rollouts(
          r, trials, [&] { return std::make_unique<NormalizedModel>(thesisTeacher, lib, f.coef); });
      // What it would have done quantised, as its hardware was to run it (never measured).
      MatrixXd rounded = sindy::quantizeAll(f.coef, q);
      Rollouts ptq = rollouts(r, trials, [&] {
        return std::make_unique<NormalizedModel>(thesisTeacher, lib, rounded);
      });
      Facts row6 = rowOf(v.name(), run, &thesisTeacherRuns);
      sim::Summary ps = sim::summarize(ptq.episodes);
      row6["ptq_mean"] = number(ps.mean);
      row6["ptq_std"] = number(ps.std);
      table6.push_back(row6);
    }
    tick("Table 6: " + v.name());
  }

  // The corrected method: every variant's grid searched in closed loop, its pick run on the
  // report seeds in fixed point.
  Facts corrected5 = Facts::array(), corrected6 = Facts::array();
  std::vector<uint64_t> reportSeeds = r.reportSeeds.seeds();
  Rollouts teacherRuns = rollouts(r, reportSeeds, [&] {
    return std::make_unique<rl::PolicyController>(rl::PolicyController{&teacher});
  });
  corrected6.push_back(rowOf(fmt::format("RL ({})", teacher.algo), teacherRuns, nullptr));
  tick("Table 6: the teacher");
  fs::create_directories(out / "laws");
  for (const Variant& v : vs) {
    sindy::SearchOptions so;
    so.base.data = c.input("rollout", "rollout.csv");
    so.base.inputs = inputs, so.base.targets = targets;
    so.base.quant = q, so.base.qat = v.qat;
    so.base.env = r.env, so.base.plant = r.plant, so.base.threads = c.threads;
    so.target = r.target;
    so.points = gridOf(r, v);
    so.evalSeeds = r.rankSeeds.seeds();
    so.threads = c.threads;
    so.onProgress = [&](double, double, const std::string&) { tick("closed loop: " + v.name()); };
    std::vector<sindy::Candidate> cs = sindy::searchStudents(so);
    const sindy::Candidate& w = cs.front();
    Facts row{{"variant", v.name()},
              {"library", v.library},
              {"optimizer", v.optimizer},
              {"qat", v.qat},
              {"ok", w.ok},
              {"points", cs.size()},
              {"terms", w.terms},
              {"multiplies", w.multiplies},
              {"quantized_mse", number(w.mse)},
              {"rank_return", w.ok ? number(w.ret) : Facts()},
              {"params", paramsText(w)},
              {"error", w.error}};
    if (!w.ok) {
      corrected5.push_back(row);
      corrected6.push_back({{"policy", v.name()}, {"mean", Facts()}, {"error", w.error}});
      tick("Table 6: " + v.name());
      continue;
    }
    std::string lawFile = (out / "laws" / (v.name() + ".law")).string();
    writeFileAtomic(lawFile, w.law);
    row["law"] = "thesis/laws/" + v.name() + ".law";
    corrected5.push_back(row);
    CompileOptions co;
    co.target = r.target; // the fixed point the run's hardware computes
    CompiledDesign d = compileLawText(lawFile, w.law, co);
    Rollouts run =
        rollouts(r, reportSeeds, [&] { return std::make_unique<sim::FixedLaw>(d.tape); });
    Facts row6 = rowOf(v.name(), run, &teacherRuns);
    row6["dsp_multiplies"] = d.dspMultiplies;
    corrected6.push_back(row6);
    tick("Table 6: " + v.name());
  }
  doc["table5"] = {{"quant", r.thesisQuant},
                   {"thesis", table5},
                   {"corrected", corrected5},
                   {"rank_seeds", r.rankSeeds.text()}};
  doc["table6"] = {{"trials", r.thesisTrials.text()},
                   {"thesis", table6},
                   {"report_seeds", r.reportSeeds.text()},
                   {"corrected", corrected6}};
  writeFileAtomic((out / "thesis.json").string(), doc.dump(2) + "\n");

  Facts f;
  f["tables"] = true;
  f["thesis_teacher"] = thesisPick.run;
  f["corrected_teacher"] = correctedRun;
  // The best student of each Table 6 (its first row is the teacher).
  auto bestOf = [](const Facts& rows) {
    double b = -std::numeric_limits<double>::infinity();
    std::string name;
    Facts ptq;
    for (size_t i = 1; i < rows.size(); ++i)
      if (rows[i].at("mean").is_number() && rows[i].at("mean").get<double>() > b)
        b = rows[i].at("mean"), name = rows[i].at("policy"),
        ptq = rows[i].value("ptq_mean", Facts());
    Facts best{{"variant", name}, {"mean", number(b)}};
    if (!ptq.is_null()) best["ptq_mean"] = ptq;
    return best;
  };
  f["thesis_best"] = bestOf(table6);
  f["corrected_best"] = bestOf(corrected6);
  return f;
}

namespace {

Json thesisOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["tables"] = r.thesisTables;
  if (r.thesisTables) {
    j["teacher_trials"] = r.thesisTeacherTrials.text();
    j["trials"] = r.thesisTrials.text();
    j["quant"] = r.thesisQuant;
    j["libraries"] = r.thesisLibraries;
    j["thresholds"] = r.thesisThresholds;
    j["alphas"] = r.thesisAlphas;
    j["bounds"] = r.thesisBounds;
    j["rank_seeds"] = r.rankSeeds.text();
    j["report_seeds"] = r.reportSeeds.text();
    j["target"] = r.target;
    j["rollout"] = {r.rolloutEpisodes, r.rolloutFirstSeed};
    j["shape_reward"] = r.shapeReward;
  }
  return j;
}

std::string thesisSummary(const Facts& f) {
  if (!f.value("tables", false)) return "not in this preset (--preset thesis)";
  auto best = [&](const char* k) {
    const Facts& b = f.at(k);
    if (!b.at("mean").is_number()) return std::string("none");
    std::string text =
        fmt::format("{} {:.1f}", b.at("variant").get<std::string>(), b.at("mean").get<double>());
    if (b.contains("ptq_mean"))
      text += fmt::format(" ({:.1f} quantised)", b.at("ptq_mean").get<double>());
    return text;
  };
  return fmt::format("teacher {} (10 episodes) vs {}; best student {} vs {}",
                     f.value("thesis_teacher", ""), f.value("corrected_teacher", ""),
                     best("thesis_best"), best("corrected_best"));
}

} // namespace

const StageSpec& thesisStage() {
  static const StageSpec s{"thesis",
                           {"train", "rollout"},
                           "the thesis's Tables 3, 5 and 6, its method and the corrected one",
                           thesisOptions,
                           runThesis,
                           thesisSummary};
  return s;
}

} // namespace shiftlaw::pipeline
