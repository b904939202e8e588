// The stages' results as types (pipeline/stage_results.h): each file reads into its fields, the
// files a pipeline stage writes read back to what was written, and a file that lacks a key is a
// clear error naming the file, never a JSON exception. The JSON texts here are written by hand
// from the files' documented shapes (pipeline/stages.h, docs/cli.md), not by the code under test.
#include "compiler/targets/fit.h"
#include "pipeline/stage_results.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>

namespace shiftlaw::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(StageResults, VerifyReadsItsKeysAndWritesThemBack) {
  Json j = Json::parse(R"j({"passed": true, "vectors": 100008, "corners": 8,
                           "error_bound": 0.000117, "max_observed_error": 9.2e-05,
                           "searched_error": 0.000106, "search_evaluations": 2000000,
                           "witness": "x=3 (0.1) (output u)", "failure": ""})j");
  VerifyRecord v = VerifyRecord::read(j);
  EXPECT_TRUE(v.passed);
  EXPECT_EQ(v.vectors, 100008u);
  EXPECT_EQ(v.corners, 8u);
  EXPECT_DOUBLE_EQ(v.errorBound, 0.000117);
  EXPECT_DOUBLE_EQ(v.maxObservedError, 9.2e-05);
  // The worst error is the search's where it found more than the random vectors (issue 32: the
  // report quoted the random vectors' alone).
  EXPECT_DOUBLE_EQ(v.worstError(), 0.000106);
  EXPECT_EQ(v.searchEvaluations, 2000000u);
  EXPECT_EQ(v.json(), j) << "the same keys, in the same order";
  // A record written before the search was kept reads as no search.
  for (const char* key : {"searched_error", "search_evaluations", "witness"})
    j.erase(key);
  VerifyRecord old = VerifyRecord::read(j);
  EXPECT_DOUBLE_EQ(old.worstError(), 9.2e-05);
  EXPECT_EQ(old.searchEvaluations, 0u);
}

TEST(StageResults, SweepKeepsItsGapsAsNulls) {
  // A point that could not be fitted is null, not zero; a plant without a success rule has no
  // success numbers.
  SweepRecord s;
  s.seeds = "0..999";
  s.library = "poly2";
  s.threshold = 0.05;
  s.refined = true;
  s.refineEvaluations = 2000;
  s.floatReturn = -143.1;
  s.floatTerms = 9;
  s.sbqRanges.push_back({"-6:7", {7, -145.5, std::nullopt}, {std::nullopt, std::nullopt, 0.5}});
  s.portBits.push_back({10, std::nullopt, std::nullopt});
  Json j = s.json();
  EXPECT_TRUE(j["float_success"].is_null());
  EXPECT_TRUE(j["sbq_ranges"][0]["qat"]["terms"].is_null());
  EXPECT_EQ(j["sbq_ranges"][0]["ptq"]["terms"], 7);
  EXPECT_TRUE(j["port_bits"][0]["return"].is_null());
  SweepRecord back = SweepRecord::read(j);
  EXPECT_EQ(back.json(), j);
  EXPECT_FALSE(back.sbqRanges[0].qat.ret.has_value());
  EXPECT_DOUBLE_EQ(*back.sbqRanges[0].qat.success, 0.5);
  EXPECT_DOUBLE_EQ(*back.floatReturn, -143.1);
}

TEST(StageResults, CandidatesRoundTripWithAFailedOne) {
  CandidatesResult c{"2000..2199", "sbq:-6:7", {}};
  c.candidates.push_back({"poly2", 0.05, 0.0, true, false, true, 7, 5, 0.01, -145.2, 0.9, 0.91, 3,
                          true, "", "u = s\n"});
  c.candidates.push_back({"poly3", 0.01, 0.0, false, true, false, 21, 0, 0.02, std::nullopt,
                          std::nullopt, std::nullopt, std::nullopt, false, "too many", ""});
  Json j = c.json();
  EXPECT_TRUE(j["candidates"][1]["return"].is_null());
  CandidatesResult back = CandidatesResult::read(j);
  ASSERT_EQ(back.candidates.size(), 2u);
  EXPECT_EQ(back.candidates[1].error, "too many");
  EXPECT_FALSE(back.candidates[1].ret.has_value());
  EXPECT_FALSE(back.candidates[1].spectralRadius.has_value());
  EXPECT_DOUBLE_EQ(*back.candidates[0].fixedSpectralRadius, 0.91);
  EXPECT_EQ(*back.candidates[0].unstableVehicles, 3);
  EXPECT_FALSE(back.candidates[1].unstableVehicles.has_value());
  EXPECT_EQ(back.json(), j);
}

TEST(StageResults, SynthCountsLogicCellsWherePlacedAndNoneWhereTooLarge) {
  Json j = Json::parse(R"({
    "cells": {"SB_CARRY": 120, "SB_LUT4": 700}, "dsps": 7, "luts": 700, "ffs": 592,
    "carries": 120, "fmax_mhz": 53.6,
    "utilization": {"ICESTORM_LC": {"available": 5280, "used": 817},
                    "ICESTORM_DSP": {"available": 8, "used": 7}},
    "baseline": {"cells": {}, "dsps": 26, "luts": 300, "ffs": 84, "carries": 40,
                 "style": "naive", "fits": false}})");
  SynthResult s = SynthResult::read(j);
  EXPECT_EQ(s.design.logicCells(), 817) << "placed cells, not LUTs";
  EXPECT_EQ(s.design.dspAvailable, 8);
  EXPECT_EQ(s.design.cellsOfType("SB_CARRY"), 120);
  EXPECT_EQ(s.design.cellsOfType("SB_RAM40_4K"), 0);
  EXPECT_DOUBLE_EQ(*s.design.fmaxMhz, 53.6);
  EXPECT_TRUE(s.design.placed) << "an older synth.json: placed where it has an Fmax";
  EXPECT_FALSE(s.design.fits.has_value()) << "an older synth.json said nothing of the design";
  EXPECT_FALSE(s.baseline.logicCells().has_value()) << "too large to place";
  EXPECT_EQ(s.baseline.fits, false);
  EXPECT_FALSE(s.baseline.placed);
  EXPECT_FALSE(s.baseline.fmaxMhz.has_value());
  EXPECT_EQ(s.baseline.style, "naive");
  // A target that does not place: no logic cells claimed (issue 32: LUTs were shown as placed
  // logic cells), no Fmax, and a family rather than a part: no fit either way.
  j["baseline"].erase("fits");
  j["placed"] = false;
  j.erase("utilization");
  j.erase("fmax_mhz");
  s = SynthResult::read(j);
  EXPECT_FALSE(s.design.logicCells().has_value());
  EXPECT_FALSE(s.design.placed);
  EXPECT_EQ(s.design.luts, 700);
  EXPECT_FALSE(s.design.dspAvailable.has_value());
  EXPECT_FALSE(s.design.fmaxMhz.has_value());
  EXPECT_FALSE(s.baseline.logicCells().has_value());
  EXPECT_FALSE(s.baseline.fits.has_value());
}

// The fit check (compiler/targets/fit.h) over every resource of the part, the logic cells
// bounded below by what one iCE40 cell holds: a LUT, a flip-flop and a carry.
TEST(StageResults, TheFitCheckCountsEveryResource) {
  const TargetCaps& up5k = targetCaps("ice40up5k");
  ResourceUse small{7, 700, 592, 120, 4, std::nullopt};
  EXPECT_TRUE(fitProblems(up5k, small).empty());
  // 11,090 LUTs on the HX8K's 7,680 cells, and no DSPs at all there.
  const TargetCaps& hx8k = targetCaps("ice40hx8k");
  ResourceUse naive{0, 11090, 84, 300, 0, std::nullopt};
  std::vector<FitProblem> p = fitProblems(hx8k, naive);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].resource, "logic cells");
  EXPECT_EQ(p[0].needs, 11090);
  EXPECT_EQ(p[0].has, 7680);
  // Flip-flops alone can overflow the cells; so can DSPs and block RAMs, all named at once.
  ResourceUse big{20, 100, 6000, 0, 146, std::nullopt};
  p = fitProblems(up5k, big);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(describeFitProblems(p),
            "20 DSPs (8 on the part), 6000 logic cells (5280 on the part), 146 block RAMs (30 on "
            "the part)");
  // A placed count is the truth: packing can need more cells than the bound.
  ResourceUse placed{7, 5000, 5000, 0, 0, 5300};
  EXPECT_EQ(fitProblems(up5k, placed).size(), 1u);
  // A family is no part: nothing to fit.
  EXPECT_FALSE(fitKnown(targetCaps("xc7")));
  EXPECT_TRUE(fitProblems(targetCaps("xc7"), big).empty());
}

TEST(StageResults, EpisodesKeepEachReturnAndTheOptionalSuccess) {
  Json j = Json::parse(R"({"env": "delfly", "mode": "rtl", "count": 2, "mean": -1.5, "std": 0.5,
    "median": -1.5, "min": -2, "max": -1, "success_rate": 0.5, "settling_time_median": 0.8,
    "rtl_equals_fixed": true,
    "episodes": [{"seed": 0, "return": -2.0}, {"seed": 1, "return": -1.0}]})");
  EpisodesResult e = EpisodesResult::read(j);
  EXPECT_EQ(e.returns, (std::vector<double>{-2.0, -1.0}));
  EXPECT_DOUBLE_EQ(e.min, -2);
  EXPECT_DOUBLE_EQ(*e.successRate, 0.5);
  EXPECT_TRUE(e.rtlEqualsFixed);
  j.erase("success_rate");
  j.erase("settling_time_median");
  e = EpisodesResult::read(j);
  EXPECT_FALSE(e.successRate.has_value());
  EXPECT_FALSE(e.settlingTimeMedian.has_value());
}

TEST(StageResults, TheTeacherIsFoundByName) {
  Json j = Json::parse(R"({"teacher": "td3-s1", "preset": "zoo", "select_seeds": "1000..1199",
    "runs": [{"name": "sac-s0", "algo": "sac", "steps": 20000, "seconds": 9.5,
              "diverged": false, "select_mean": -150.0, "select_std": 80.0},
             {"name": "td3-s1", "algo": "td3", "steps": 20000, "seconds": 8.0,
              "diverged": true, "select_mean": null, "select_std": null}]})");
  TrainResult t = TrainResult::read(j);
  EXPECT_EQ(t.teacherAlgo(), "td3");
  EXPECT_FALSE(t.runs[1].selectMean.has_value());
  t.teacher = "ppo-s2";
  EXPECT_EQ(t.teacherAlgo(), "") << "no run of that name";
}

TEST(StageResults, AThesisFileWithoutTablesReadsAsNone) {
  ThesisResult t = ThesisResult::read(Json::parse(R"({"tables": false})"));
  EXPECT_FALSE(t.tables);
  EXPECT_TRUE(t.table6.thesis.empty());
  ScenariosResult s = ScenariosResult::read(Json::parse(R"({"seeds": "0..999", "scenarios": []})"));
  EXPECT_TRUE(s.scenarios.empty());
  EXPECT_FALSE(s.recovery.has_value());
}

TEST(StageResults, AFileThatLacksAKeyIsAClearErrorNamingItAndTheKey) {
  fs::path dir = fs::temp_directory_path() / ("shiftlaw-stage-results-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string path = (dir / "verify.json").string();
  writeFileAtomic(path, R"({"passed": true, "vectors": 10, "corners": 2, "error_bound": 0.1})");
  try {
    readStageResult<VerifyRecord>(path);
    ADD_FAILURE() << "read a verify.json without max_observed_error";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-run-cache");
    std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("max_observed_error"), std::string::npos) << what;
    EXPECT_NE(what.find("--force"), std::string::npos) << what;
  }
  writeFileAtomic(path, "{\"passed\": tru");
  EXPECT_THROW(readStageResult<VerifyRecord>(path), UserError) << "not JSON";
  fs::remove_all(dir);
}

} // namespace
} // namespace shiftlaw::pipeline
