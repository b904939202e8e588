// The shiftlaw command: exit statuses (0 ok, 1 check failed, 2 bad input), diagnostics on
// stderr, atomic and deterministic outputs, and verify catching tampered designs.
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

std::string compileCmd(const std::string& law, const fs::path& out, const std::string& extra = "") {
  return binary() + " compile " + law + " --out " + out.string() + " " + extra;
}

TEST(Cli, CompileWritesTheDesign) {
  fs::path out = scratchDir("compile") / "d";
  RunResult r = run(compileCmd(examplePath("thesis_xyz.law"), out, "--max-error 0.02"));
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"thesis_xyz.v", "thesis_xyz.c", "thesis_xyz.h", "thesis_xyz.ir",
                        "model.json", "law_impl.json", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "left a temporary file";
}

TEST(Cli, OutputIsByteIdenticalAcrossRuns) {
  fs::path base = scratchDir("determinism");
  ASSERT_EQ(run(compileCmd(examplePath("two_output.law"), base / "a")).status, 0);
  ASSERT_EQ(run(compileCmd(examplePath("two_output.law"), base / "b")).status, 0);
  for (const char* f :
       {"two_output.v", "two_output.c", "two_output.h", "model.json", "report.json"})
    EXPECT_EQ(readFile(base / "a" / f), readFile(base / "b" / f)) << f;
}

TEST(Cli, BadInputExitsTwoWithLocationAndWritesNothing) {
  fs::path dir = scratchDir("bad");
  std::ofstream(dir / "bad.law") << "input x in [-1, 1]\noutput u in [-1, 1]\nu = x * (y + 1)\n";
  RunResult r = run(compileCmd((dir / "bad.law").string(), dir / "out"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad.law:3:10: error: unknown name 'y'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("^"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out")) << "a failed compile must not write outputs";
}

TEST(Cli, UsageErrorsExitTwo) {
  fs::path dir = scratchDir("usage");
  EXPECT_EQ(run(binary() + " compile").status, 2);
  EXPECT_EQ(run(binary() + " frobnicate").status, 2);
  EXPECT_EQ(run(compileCmd("/nonexistent.law", dir / "o")).status, 2);
  EXPECT_EQ(run(compileCmd(examplePath("pendulum.law"), dir / "o", "--coeffs nope")).status, 2);
  EXPECT_EQ(run(compileCmd(examplePath("pendulum.law"), dir / "o", "--print-after bogus")).status,
            2);
  EXPECT_EQ(run(compileCmd(examplePath("pendulum.law"), dir / "o", "--max-error -1")).status, 2);
  EXPECT_EQ(run(compileCmd(examplePath("pendulum.law"), dir / "o", "--dialect cobol")).status, 2);
  RunResult dsp = run(compileCmd(examplePath("pendulum.law"), dir / "o", "--dsp 0"));
  EXPECT_EQ(dsp.status, 2);
  EXPECT_NE(dsp.out.find("--dsp: 0 is out of range: expected an integer in [1, 1024]"),
            std::string::npos)
      << dsp.out;
  EXPECT_EQ(run(binary() + " verify " + (dir / "nothing").string()).status, 2);
}

TEST(Cli, EmitPrintsAStage) {
  fs::path dir = scratchDir("emit");
  RunResult r = run(compileCmd(examplePath("pendulum.law"), dir / "o", "--emit ir"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("module @pendulum {"), std::string::npos);
  EXPECT_NE(r.out.find("= mul %"), std::string::npos);
}

TEST(Cli, VerifyCatchesATamperedDesign) {
  fs::path base = scratchDir("tamper");
  ASSERT_EQ(run(compileCmd(examplePath("pendulum.law"), base / "good")).status, 0);
  RunResult ok = run(binary() + " verify " + (base / "good").string() + " --vectors 2000");
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("verify: PASSED 2008 vectors"), std::string::npos) << ok.out;

  // A claimed error bound tighter than the truth is caught, with the failing vector.
  fs::copy(base / "good", base / "bound", fs::copy_options::recursive);
  std::string report = readFile(base / "bound" / "report.json");
  size_t p = report.find("\"error_bound\": ");
  size_t e = report.find(',', p);
  report.replace(p, e - p, "\"error_bound\": 1e-9");
  std::ofstream(base / "bound" / "report.json") << report;
  RunResult bound = run(binary() + " verify " + (base / "bound").string() + " --vectors 2000");
  EXPECT_EQ(bound.status, 1) << bound.out;
  EXPECT_NE(bound.out.find("beyond the error bound"), std::string::npos) << bound.out;

  // A C model that computes something else is caught bit for bit.
  fs::copy(base / "good", base / "cmodel", fs::copy_options::recursive);
  std::string c = readFile(base / "cmodel" / "pendulum.c");
  size_t plus = c.find(" + ");
  ASSERT_NE(plus, std::string::npos);
  c.replace(plus, 3, " - ");
  std::ofstream(base / "cmodel" / "pendulum.c") << c;
  RunResult cm = run(binary() + " verify " + (base / "cmodel").string() + " --vectors 2000");
  EXPECT_EQ(cm.status, 1) << cm.out;
  EXPECT_NE(cm.out.find("RTL "), std::string::npos) << cm.out;
}

// verify's targeted search: it starts from the worst random vectors, so what it finds is at
// least as bad as they are, and never beyond the proven bound; its witness names every input.
TEST(Cli, VerifySearchesForTheWorstInput) {
  fs::path dir = scratchDir("search");
  ASSERT_EQ(run(compileCmd(examplePath("thesis_xyz.law"), dir / "d", "--max-error 0.02")).status,
            0);
  RunResult r = run(binary() + " verify " + (dir / "d").string() + " --search 20000");
  ASSERT_EQ(r.status, 0) << r.out;
  auto number = [&](const std::string& after) {
    size_t at = r.out.find(after);
    EXPECT_NE(at, std::string::npos) << after << " in " << r.out;
    return at == std::string::npos ? 0.0 : std::stod(r.out.substr(at + after.size()));
  };
  double random = number("max |error| "), bound = number("<= error_bound "),
         searched = number("evaluations): |error| ");
  EXPECT_GE(searched, random);
  EXPECT_LE(searched, bound);
  EXPECT_NE(r.out.find("(20000 evaluations)"), std::string::npos) << r.out;
  for (const char* input : {"x=", "y=", "z=", "(output u)"})
    EXPECT_NE(r.out.find(input), std::string::npos) << input << " in " << r.out;
  EXPECT_NEAR(number("error_bound / worst found = "), bound / searched, 1e-3 * bound / searched);
  RunResult none = run(binary() + " verify " + (dir / "d").string() + " --search 0");
  ASSERT_EQ(none.status, 0) << none.out;
  EXPECT_EQ(none.out.find("worst input found by search"), std::string::npos) << none.out;
}

} // namespace

namespace {

/// The JSON `analyze` wrote.
nlohmann::json analyzeJson(const std::string& args, const fs::path& json, RunResult* out) {
  *out = run(binary() + " analyze " + args + " --json " + json.string());
  if (out->status != 0) return {};
  return nlohmann::json::parse(readFile(json));
}

} // namespace

// The flight PD at hover: stable, with a gain margin on both sides of 1, a delay margin in
// steps and ms, the horizontal position set apart, and a rounding bound per analysed state.
TEST(Cli, AnalyzeTheFlightPdAtHover) {
  fs::path dir = scratchDir("analyze-pd");
  RunResult r;
  nlohmann::json j =
      analyzeJson("--env delfly --law " + examplePath("delfly_pd.law"), dir / "a.json", &r);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("spectral radius"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("delay margin"), std::string::npos) << r.out;
  EXPECT_EQ(j["operating_point"]["name"], "hover");
  EXPECT_EQ(j["neutral_states"], nlohmann::json::array({"x"}));
  for (const char* law : {"written", "implemented"}) {
    const nlohmann::json& f = j[law];
    EXPECT_TRUE(f["stable"].get<bool>()) << law;
    EXPECT_LT(f["spectral_radius"].get<double>(), 1) << law;
    EXPECT_EQ(f["eigenvalues"].size(), 8u) << law;
    EXPECT_GT(f["gain_margin_up"].get<double>(), 1) << law;
    int steps = f["delay_margin_steps"].get<int>();
    EXPECT_GE(steps, 1) << law;
    EXPECT_DOUBLE_EQ(f["delay_margin_ms"].get<double>(), 5.0 * steps) << law; // 200 Hz
  }
  EXPECT_EQ(j["implemented"]["rounding_bound"].size(), 8u);
  // The same loop at 500 Hz: the margin in ms is the physical one, so it stays about the same
  // while the step count grows.
  nlohmann::json fast = analyzeJson(
      "--env delfly --control-hz 500 --law " + examplePath("delfly_pd.law"), dir / "b.json", &r);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_GT(fast["written"]["delay_margin_steps"].get<int>(),
            j["written"]["delay_margin_steps"].get<int>());
}

// The default pendulum student of docs/distill.md at upright: its rate terms cancel
// (192 thdot - 192 cos_th thdot), so the loop has no damping: a determinant of exactly 1 and a
// complex pair on the unit circle (docs/analysis.md).
TEST(Cli, AnalyzeShowsTheMarginalPendulumStudent) {
  fs::path dir = scratchDir("analyze-student");
  RunResult r;
  nlohmann::json j = analyzeJson("--env pendulum --law " + examplePath("pendulum_student.law"),
                                 dir / "a.json", &r);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NEAR(j["written"]["spectral_radius"].get<double>(), 1, 1e-6);
  EXPECT_NEAR(j["written"]["gain"]["torque"]["thdot"].get<double>(), 0, 1e-6);
  EXPECT_NEAR(j["written"]["gain"]["torque"]["th"].get<double>(), 120 - 160, 1e-6);
  EXPECT_EQ(j["written"]["gain_margin_up"], nullptr); // not stable: no margins
}

TEST(Cli, AnalyzeRefusesWhatItCannotDo) {
  RunResult none = run(binary() + " analyze --env pendulum");
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("--law"), std::string::npos) << none.out;
  fs::path dir = scratchDir("analyze-car");
  fs::path law = dir / "car.law";
  std::ofstream(law) << "input p in [-1.2, 0.6]\ninput v in [-0.07, 0.07]\noutput f in [-1, 1]\n"
                        "f = 10*v\n";
  RunResult car;
  nlohmann::json j = analyzeJson("--env mountaincar --law " + law.string(), dir / "a.json", &car);
  ASSERT_EQ(car.status, 0) << car.out;
  EXPECT_EQ(j["analysis"], nullptr);
  EXPECT_NE(car.out.find("no operating point"), std::string::npos) << car.out;
  RunResult wrong = run(binary() + " analyze --env pendulum --law " + law.string());
  EXPECT_EQ(wrong.status, 2) << wrong.out; // two inputs for a plant that observes three
}
