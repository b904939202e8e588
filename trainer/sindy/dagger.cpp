#include "trainer/sindy/dagger.h"

#include "sim/episode.h"
#include "sim/rollout_csv.h"
#include "support/diagnostics.h"
#include "trainer/rl/policy.h"
#include "trainer/sindy/refine.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>

namespace shiftlaw::sindy {

namespace {

/// The student moves the plant; each step's row (in the data's columns, as the rollout CSV
/// defines them) records what the teacher would have done.
struct Relabeler {
  const rl::Policy& teacher;
  sim::FloatLaw& student;
  const std::vector<std::string>& columns;
  sim::RolloutCsv layout;
  int actions;
  std::vector<std::vector<double>>& rows;
  double episode = 0;
  int step = 0;

  void beginEpisode(uint64_t) { step = 0; }
  void act(const float* obs, double* action) {
    sim::RolloutStep s;
    s.episode = episode;
    s.step = step++;
    s.observation.assign(obs, obs + teacher.obsSize);
    s.normalized.resize(static_cast<size_t>(teacher.obsSize));
    teacher.normalizedObservation(obs, s.normalized.data());
    s.action.resize(static_cast<size_t>(actions));
    teacher.plantAction(obs, s.action.data());
    rows.push_back(layout.values(columns, s));
    student.act(obs, action);
  }
};

} // namespace

DaggerResult distillWithDagger(const DistillOptions& base, const DaggerOptions& o) {
  if (!base.env) userError(nullptr, {}, "E-usage", "--dagger runs the teacher's plant: give --env");
  rl::Policy teacher = rl::Policy::load(o.teacher);
  if (teacher.env != *base.env)
    userError(nullptr, {}, "E-usage",
              fmt::format("--teacher was trained on {}, not {}",
                          sim::envName(teacher.registeredPlant()), sim::envName(*base.env)));
  Dataset data = base.dataset ? *base.dataset : readCsv(base.data);
  if (data.column("episode") < 0)
    userError(nullptr, {}, "E-usage", "--dagger adds episodes: the data needs an 'episode' column");
  DaggerResult result;
  double bestReturn = -std::numeric_limits<double>::infinity();
  for (int round = 0; round <= o.rounds; ++round) {
    DistillOptions d = base;
    d.dataset = &data;
    DistillResult r = distill(d);
    sim::FloatLaw student = studentLaw(r.library, r.quantized, r.inputRanges, r.targetRanges);
    std::vector<std::vector<double>> rows;
    Relabeler relabel{teacher,
                      student,
                      data.columns,
                      sim::RolloutCsv(*base.env),
                      static_cast<int>(sim::actionNames(*base.env).size()),
                      rows};
    double total = 0;
    sim::withPlant(*base.env, base.plant, [&](auto plant) {
      for (int e = 0; e < o.episodes; ++e) {
        // The same starts every round, so the rounds' returns compare like with like.
        uint64_t seed = o.firstSeed + static_cast<uint64_t>(e);
        relabel.episode = -1.0 - (round * o.episodes + e); // apart from the teacher's ids
        total += sim::runEpisode(plant, relabel, seed).ret;
      }
      return 0;
    });
    DaggerRound info{data.values.rows(), r.nonzeros, total / o.episodes, r.quantized};
    result.rounds.push_back(info);
    if (info.studentReturn > bestReturn) {
      bestReturn = info.studentReturn;
      result.best = std::move(r);
      result.bestRound = static_cast<size_t>(round);
    }
    if (round == o.rounds) break;
    // New rows go first: the held-out episodes stay the teacher's last ones.
    Eigen::MatrixXd grown(data.values.rows() + static_cast<long>(rows.size()), data.values.cols());
    for (size_t k = 0; k < rows.size(); ++k)
      grown.row(static_cast<long>(k)) =
          Eigen::Map<const Eigen::RowVectorXd>(rows[k].data(), static_cast<long>(rows[k].size()));
    grown.bottomRows(data.values.rows()) = data.values;
    data.values = std::move(grown);
  }
  // The record says where the kept law came from.
  nlohmann::ordered_json rounds = nlohmann::ordered_json::array();
  for (const DaggerRound& r : result.rounds) {
    std::vector<std::vector<double>> coef(static_cast<size_t>(r.coefficients.rows()));
    for (long t = 0; t < r.coefficients.rows(); ++t)
      for (long f = 0; f < r.coefficients.cols(); ++f)
        coef[static_cast<size_t>(t)].push_back(r.coefficients(t, f));
    rounds.push_back({{"samples", r.samples},
                      {"terms", r.terms},
                      {"student_return", r.studentReturn},
                      {"coefficients", coef}});
  }
  result.best.record["dagger"] = {{"teacher", o.teacher},
                                  {"episodes_per_round", o.episodes},
                                  {"first_seed", o.firstSeed},
                                  {"rounds", rounds},
                                  {"kept_round", result.bestRound}};
  return result;
}

} // namespace shiftlaw::sindy
