// A plant defined here, outside sim/plants and the registry, goes through the whole flow the
// product runs on its own plants: train a teacher, evaluate it, distil a student from its
// episodes, compile the student and co-simulate the Verilog against it. What a new plant needs
// is what this file declares (docs/architecture.md, "Adding a plant"); nothing in the
// libraries is told about it.
#include "compiler/driver/compile.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/rng.h"
#include "sim/rtl/cosim.h"
#include "sim/rtl/design_dir.h"
#include "support/run.h"
#include "trainer/rl/config.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/plant_env.h"
#include "trainer/sindy/distill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numeric>

using namespace shiftlaw;
using namespace shiftlaw::testing;

namespace {

/// A mass on a frictionless rail, pushed toward the origin: x' = v, v' = u (1 kg, u in
/// [-1, 1] N), explicit Euler at 20 Hz for 5 s. The quadratic cost makes the best controller a
/// linear state feedback (LQR), so a good student is a short polynomial.
struct DoubleIntegrator {
  static constexpr const char* kName = "double_integrator";
  static constexpr int kObs = 2, kAct = 1, kMaxSteps = 100;
  static constexpr std::array<sim::Signal, kObs> kObservations = {
      {{"x", "m"}, {"v", "m/s"}}}; // no guaranteed range: the student's ports come from data
  static constexpr std::array<sim::Signal, kAct> kActions = {{{"push", "N", -1, 1}}};
  static constexpr double kControlDt = 0.05; ///< s
  double x = 0, v = 0;
  int steps = 0;

  void reset(uint64_t seed) {
    sim::Pcg64 rng(seed);
    x = rng.uniform(-1, 1);
    v = rng.uniform(-0.5, 0.5);
    steps = 0;
  }
  void observe(float* obs) const {
    obs[0] = static_cast<float>(x);
    obs[1] = static_cast<float>(v);
  }
  sim::StepResult step(const double* action) {
    double u = std::clamp(action[0], -1.0, 1.0);
    double cost = x * x + 0.1 * v * v + 0.01 * u * u;
    x += v * kControlDt;
    v += u * kControlDt;
    ++steps;
    return {-cost, false, steps >= kMaxSteps};
  }
  double actionHalfRange(int) const { return kActions[0].hi; }
};

/// Does nothing: the open-loop return every controller must beat.
struct ZeroController {
  void act(const float*, double*) {}
};

std::vector<uint64_t> seedRange(uint64_t first, size_t n) {
  std::vector<uint64_t> s(n);
  std::iota(s.begin(), s.end(), first);
  return s;
}

double meanReturn(const std::vector<sim::EpisodeRecord>& episodes) {
  double sum = 0;
  for (const auto& e : episodes)
    sum += e.ret;
  return sum / static_cast<double>(episodes.size());
}

/// The teacher's episodes as distill reads a rollout CSV: episode, x, v, push.
sindy::Dataset rolloutDataset(const rl::Policy& teacher, const std::vector<uint64_t>& seeds) {
  std::vector<std::array<double, 4>> rows;
  for (size_t k = 0; k < seeds.size(); ++k) {
    rl::PolicyController c{&teacher};
    sim::TrajectoryLog log;
    sim::runEpisode(DoubleIntegrator{}, c, seeds[k], &log);
    for (size_t t = 0; t < log.reward.size(); ++t)
      rows.push_back({static_cast<double>(k), log.obs[2 * t], log.obs[2 * t + 1], log.act[t]});
  }
  sindy::Dataset data;
  data.columns = {"episode", "x", "v", "push"};
  data.values.resize(static_cast<long>(rows.size()), 4);
  for (size_t r = 0; r < rows.size(); ++r)
    for (long c = 0; c < 4; ++c)
      data.values(static_cast<long>(r), c) = rows[r][static_cast<size_t>(c)];
  return data;
}

/// The largest |x| over the last second of an episode: where a controller holds the mass.
double holdError(const sim::TrajectoryLog& log) {
  double worst = 0;
  size_t steps = log.reward.size(), last = static_cast<size_t>(1 / DoubleIntegrator::kControlDt);
  for (size_t t = steps - last; t < steps; ++t)
    worst = std::max(worst, std::fabs(static_cast<double>(log.obs[2 * t])));
  return worst;
}

TEST(ToyPlant, TrainsEvaluatesDistilsAndCosimulatesWithoutARegistryEntry) {
  const DoubleIntegrator toy;
  const std::vector<uint64_t> evalSeeds = seedRange(1000, 20);

  // Train: PPO through the trainer's generic plant adapter.
  rl::RunConfig run;
  run.algo = "ppo";
  run.steps = 40000;
  run.seed = 0;
  run.ppo.nSteps = 1000;
  rl::TrainResult trained = rl::train(rl::envSource(toy), run);
  ASSERT_FALSE(trained.diverged) << trained.divergence;
  const rl::Policy& teacher = trained.policy;
  EXPECT_FALSE(teacher.env.has_value()); // not a registry plant: nothing to save by name
  EXPECT_EQ(teacher.actionHalfRange, std::vector<double>{1.0});

  // Evaluate: the teacher against doing nothing, and where it holds the mass.
  double open = meanReturn(sim::evaluate(
      toy, [] { return std::make_unique<ZeroController>(); }, evalSeeds, 1));
  double teacherReturn = meanReturn(sim::evaluate(
      toy, [&] { return std::make_unique<rl::PolicyController>(rl::PolicyController{&teacher}); },
      evalSeeds, 1));
  EXPECT_GT(teacherReturn, 0.2 * open) << "teacher " << teacherReturn << ", open loop " << open;
  rl::PolicyController c{&teacher};
  sim::TrajectoryLog teacherLog;
  sim::runEpisode(toy, c, evalSeeds.front(), &teacherLog);
  EXPECT_LT(holdError(teacherLog), 0.15);

  // Distil: a linear student of the teacher's episodes, its ranges from the data (no plant
  // in the registry to give them), as SBQ coefficients.
  sindy::Dataset data = rolloutDataset(teacher, seedRange(0, 40));
  sindy::DistillOptions d;
  d.dataset = &data;
  d.inputs = {"x", "v"};
  d.targets = {"push"};
  d.library = "poly:1";
  d.fit.threshold = 0.05;
  d.quant = Quantizer::parse("sbq", Quantizer::Flag::Quant);
  sindy::DistillResult student = sindy::distill(d);
  EXPECT_LT(student.quantizedTestMse, 0.05) << student.lawText;
  EXPECT_GE(student.nonzeros, 2) << student.lawText; // it must feed back both x and v

  // Compile, write the design, and co-simulate its Verilog with the toy plant.
  CompileOptions co;
  co.target = "ice40up5k";
  co.maxError = 0.01;
  CompiledDesign design = compileLawText("toy_student.law", student.lawText, co);
  std::filesystem::path dir = scratchDir("toy-plant") / "design";
  writeDesign(design, dir.string());
  sim::DesignFiles files = sim::readDesignDir(dir.string());
  auto lib = sim::RtlLibrary::load(dir.string());
  sim::CosimOptions o;
  o.seeds = evalSeeds;
  o.trajectories = true;
  sim::CosimRun cosim = sim::cosimulate(toy, lib, files.tape, files.law, o);
  ASSERT_EQ(cosim.failure, "");
  ASSERT_EQ(cosim.rtl.size(), evalSeeds.size());
  for (size_t k = 0; k < evalSeeds.size(); ++k) // bit-exact episodes: the same returns
    EXPECT_EQ(cosim.rtl[k].ret, cosim.fixed[k].ret) << "seed " << evalSeeds[k];
  EXPECT_DOUBLE_EQ(cosim.controlDt, DoubleIntegrator::kControlDt);
  EXPECT_EQ(cosim.csv.substr(0, cosim.csv.find('\n')), "mode,step,x,v,push,reward")
      << cosim.csv.substr(0, 200);

  // The hardware student controls the plant about as well as its teacher.
  double rtlReturn = meanReturn(cosim.rtl);
  std::cout << "open loop " << open << ", teacher " << teacherReturn << ", RTL student "
            << rtlReturn << ", teacher's hold |x| " << holdError(teacherLog) << "\n"
            << student.lawText;
  EXPECT_GT(rtlReturn, 1.2 * teacherReturn) << "RTL " << rtlReturn << ", teacher " << teacherReturn;
  EXPECT_GT(rtlReturn, 0.5 * open);
}

} // namespace
