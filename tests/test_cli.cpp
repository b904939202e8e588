// The shiftlaw command: exit statuses (0 ok, 1 check failed, 2 bad input), diagnostics on
// stderr, atomic and deterministic outputs, and verify catching tampered designs.
#include "support/run.h"

#include <gtest/gtest.h>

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
