// The thesis stage (pipeline/stage_thesis.cpp) on the finished pendulum run of run.fresh, with
// small grids: each table's selection is what its method says (the thesis's lowest MSE and
// 10-episode pick, the corrected closed-loop pick), its QAT rows repeat its PTQ rows, and every
// corrected number is what `shiftlaw eval` measures for the law the stage wrote.
#include "pipeline/report.h"
#include "pipeline/stages.h"
#include "tests/support/run.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/policy.h"
#include "trainer/sindy/dataset.h"
#include "trainer/sindy/library.h"
#include "trainer/sindy/optimizers.h"
#include "trainer/sindy/quantize.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace shiftlaw::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kRunDir = fs::path(SHIFTLAW_RUN_DIR) / "pendulum";

pipeline::Recipe smallRecipe() {
  pipeline::Recipe r = pipeline::recipeFor(sim::EnvId::Pendulum, "fast");
  r.thesisTables = true;
  r.thesisLibraries = {"poly:3", "hw:1"};
  r.thesisThresholds = {0.01, 0.3};
  r.thesisAlphas = {1e-3, 10};
  r.thesisBounds = {10};
  r.thesisTeacherTrials = {1000, 1009};
  r.thesisTrials = {0, 4};
  r.rankSeeds = {2000, 2009};
  r.reportSeeds = {0, 19};
  return r;
}

class ThesisStage : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(fs::exists(kRunDir / "summary.json")) << "run.fresh makes " << kRunDir;
    work_ = new fs::path(scratchDir("thesis"));
    recipe_ = new pipeline::Recipe(smallRecipe());
    std::ostringstream log;
    pipeline::StageContext c{*recipe_, kRunDir.string(), work_->string(), {}, log, 2};
    facts_ = new json(pipeline::thesisStage().run(c));
    doc_ = new json(json::parse(readFile(*work_ / "thesis.json")));
  }
  static fs::path* work_;
  static pipeline::Recipe* recipe_;
  static json *facts_, *doc_;
};
fs::path* ThesisStage::work_ = nullptr;
pipeline::Recipe* ThesisStage::recipe_ = nullptr;
json* ThesisStage::facts_ = nullptr;
json* ThesisStage::doc_ = nullptr;

double evalMean(const std::string& law, const std::string& seeds) {
  fs::path out = scratchDir("thesis-eval") / "eval.json";
  RunResult r = run(fmt::format("{} eval --env pendulum --law {} --mode fixed --seeds {} --json {}",
                                binary(), law, seeds, out.string()));
  EXPECT_EQ(r.status, 0) << r.out;
  return json::parse(readFile(out)).at("mean").get<double>();
}

TEST_F(ThesisStage, Table3PicksByTenEpisodes) {
  const json& t3 = doc_->at("table3");
  ASSERT_EQ(t3.at("thesis").size(), 1u); // the fast preset trains one SAC run
  const json& row = t3.at("thesis")[0];
  rl::Policy p = rl::Policy::load((kRunDir / "train" / "runs" / row.at("run")).string());
  rl::EnvOptions eo;
  auto ten = sim::summarize(rl::evaluatePolicy(p, recipe_->thesisTeacherTrials.seeds(), eo, 1));
  EXPECT_DOUBLE_EQ(row.at("mean").get<double>(), ten.mean);
  EXPECT_DOUBLE_EQ(row.at("std").get<double>(), ten.std);
  EXPECT_EQ(t3.at("thesis_teacher"), row.at("run"));
  json results = json::parse(readFile(kRunDir / "train" / "results.json"));
  EXPECT_EQ(t3.at("corrected_teacher"), results.at("teacher"));
  EXPECT_DOUBLE_EQ(t3.at("corrected")[0].at("report_mean").get<double>(),
                   results.at("best_per_algo").at("sac").at("report_mean").get<double>());
}

TEST_F(ThesisStage, Table5ThesisRowsAreTheLowestMseAndItsQatRepeatsPtq) {
  const json& rows = doc_->at("table5").at("thesis");
  ASSERT_EQ(rows.size(), 8u);
  sindy::Dataset data = sindy::readCsv((kRunDir / "rollout" / "rollout.csv").string());
  Eigen::MatrixXd x(data.values.rows(), 3), y(data.values.rows(), 1);
  std::vector<std::string> names{"norm_cos_th", "norm_sin_th", "norm_thdot"};
  for (long i = 0; i < 3; ++i)
    x.col(i) = data.values.col(data.column(names[static_cast<size_t>(i)]));
  y.col(0) = data.values.col(data.column("torque"));
  for (const json& row : rows) {
    SCOPED_TRACE(row.at("variant").get<std::string>());
    EXPECT_FALSE(row.at("qat_ran").get<bool>());
    if (row.at("qat").get<bool>()) {
      // Its "QAT" never ran: the row is the PTQ row of the same library and optimizer.
      bool found = false;
      for (const json& other : rows)
        if (!other.at("qat").get<bool>() && other.at("library") == row.at("library") &&
            other.at("optimizer") == row.at("optimizer")) {
          found = true;
          EXPECT_EQ(other.at("mse"), row.at("mse"));
          EXPECT_EQ(other.at("ptq_mse"), row.at("ptq_mse"));
          EXPECT_EQ(other.at("params"), row.at("params"));
        }
      EXPECT_TRUE(found);
      continue;
    }
    // No grid point fits the normalised data better than the one it kept.
    sindy::Library lib = sindy::Library::parse(names, row.at("library"));
    Eigen::MatrixXd theta = lib.evaluate(x);
    double lowest = std::numeric_limits<double>::infinity();
    int failed = 0;
    Eigen::MatrixXd lowestCoef;
    for (double a : recipe_->thesisAlphas) {
      std::vector<std::pair<double, double>> points; // threshold, bound
      if (row.at("optimizer") == "csr3")
        for (double b : recipe_->thesisBounds)
          points.push_back({a, b});
      else
        for (double t : recipe_->thesisThresholds)
          points.push_back({t, 0});
      for (auto [t, b] : points) {
        sindy::FitOptions fo;
        fo.optimizer = row.at("optimizer"), fo.threshold = t, fo.alpha = a;
        if (b > 0) {
          fo.lowerBounds = Eigen::MatrixXd::Constant(1, theta.cols(), -b);
          fo.upperBounds = Eigen::MatrixXd::Constant(1, theta.cols(), b);
        }
        try {
          Eigen::MatrixXd coef = sindy::fit(theta, y, fo).coef;
          double mse = (theta * coef.transpose() - y).squaredNorm() / static_cast<double>(y.size());
          if (std::isfinite(mse) && mse < lowest) lowest = mse, lowestCoef = coef;
        } catch (const std::exception&) {
          ++failed; // the stage passes over the same points (its "failed" count)
        }
      }
    }
    if (row.at("mse").is_null())
      EXPECT_EQ(failed, row.at("points").get<int>()) << "no point fitted, so each one failed";
    else
      EXPECT_DOUBLE_EQ(row.at("mse").get<double>(), lowest);
    EXPECT_EQ(row.at("failed").get<int>(), failed);
    if (row.at("mse").is_null()) continue;
    // PTQ-MSE: that fit rounded to the thesis's SBQ grid.
    Quantizer q = Quantizer::parse(recipe_->thesisQuant, Quantizer::Flag::Quant);
    Eigen::MatrixXd ptq = sindy::quantizeAll(lowestCoef, q);
    EXPECT_DOUBLE_EQ(row.at("ptq_mse").get<double>(),
                     (theta * ptq.transpose() - y).squaredNorm() / static_cast<double>(y.size()));
    EXPECT_EQ(row.at("nonzeros").get<long>(), (lowestCoef.array() != 0).count());
  }
}

TEST_F(ThesisStage, CorrectedNumbersAreWhatEvalMeasuresForTheWrittenLaws) {
  const json& t5 = doc_->at("table5").at("corrected");
  const json& t6 = doc_->at("table6").at("corrected");
  ASSERT_EQ(t5.size(), 8u);
  ASSERT_EQ(t6.size(), 9u); // the teacher first
  int checked = 0;
  for (size_t i = 0; i < t5.size(); ++i) {
    const json& row = t5[i];
    SCOPED_TRACE(row.at("variant").get<std::string>());
    EXPECT_EQ(t6[i + 1].at("policy"), row.at("variant"));
    if (!row.at("ok").get<bool>()) continue;
    std::string law = (*work_ / "laws" / (row.at("variant").get<std::string>() + ".law")).string();
    EXPECT_DOUBLE_EQ(row.at("rank_return").get<double>(), evalMean(law, recipe_->rankSeeds.text()));
    EXPECT_DOUBLE_EQ(t6[i + 1].at("mean").get<double>(),
                     evalMean(law, recipe_->reportSeeds.text()));
    ++checked;
  }
  EXPECT_GE(checked, 4) << "most variants compile and run";
}

TEST_F(ThesisStage, TeacherRowsAndStateErrors) {
  const json& t6 = doc_->at("table6");
  EXPECT_EQ(t6.at("thesis").size(), 9u);
  EXPECT_FALSE(t6.at("thesis")[0].contains("state_mse"));
  for (const json* rows : {&t6.at("thesis"), &t6.at("corrected")})
    for (size_t i = 1; i < rows->size(); ++i)
      if ((*rows)[i].at("mean").is_number()) EXPECT_GE((*rows)[i].at("state_mse").get<double>(), 0);
  EXPECT_TRUE(facts_->at("tables").get<bool>());
}

TEST_F(ThesisStage, TheReportShowsTheThreeTablesBothWays) {
  fs::path dir = scratchDir("thesis-report");
  fs::copy(kRunDir, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove_all(dir / "thesis");
  fs::copy(*work_, dir / "thesis", fs::copy_options::recursive);
  fs::path work = dir / ".work" / "report";
  fs::create_directories(work);
  std::ostringstream log;
  pipeline::StageContext c{*recipe_, dir.string(), work.string(), {}, log, 1};
  pipeline::reportStage().run(c);
  std::string md = readFile(work / "report.md");
  for (const char* heading :
       {"## The thesis, side by side", "### Table 3: choosing the teacher",
        "### Table 5: the eight SINDy variants", "### Table 6: the students in closed loop"})
    EXPECT_NE(md.find(heading), std::string::npos) << heading;
  // Every variant in Table 6, and the thesis's own numbers quoted beside ours.
  const json& t6 = doc_->at("table6").at("thesis");
  for (size_t i = 1; i < t6.size(); ++i)
    EXPECT_NE(md.find("| " + pipeline::thesisVariantLabel(t6[i].at("policy")) + " |"),
              std::string::npos);
  EXPECT_EQ(pipeline::thesisVariantLabel("poly_hardware_ConstrainedSR3"), "poly CSR3+QAT");
  EXPECT_EQ(pipeline::thesisVariantLabel("hw_regular_STLSQ"), "hw STLSQ");
  EXPECT_NE(md.find("-119.46"), std::string::npos);
  EXPECT_NE(md.find("-168.62"), std::string::npos);
  EXPECT_TRUE(fs::exists(work / "figures" / "thesis.png"));
  EXPECT_NE(md.find("report/figures/thesis.png"), std::string::npos);
}

TEST(ThesisStageOff, OtherPresetsWriteOnlyTheFlag) {
  pipeline::Recipe r = pipeline::recipeFor(sim::EnvId::Pendulum, "fast");
  fs::path work = scratchDir("thesis-off");
  std::ostringstream log;
  pipeline::StageContext c{r, kRunDir.string(), work.string(), {}, log, 1};
  EXPECT_FALSE(pipeline::thesisStage().run(c).at("tables").get<bool>());
  EXPECT_EQ(json::parse(readFile(work / "thesis.json")), json({{"tables", false}}));
}

} // namespace
} // namespace shiftlaw::testing
