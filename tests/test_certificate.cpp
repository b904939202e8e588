// The Gappa certificate with the real gappa: <top>.g states the datapath, its exact mirror and
// L_impl; gappa proves the compiler's bound where its interval analysis reaches it, never proves
// a halved bound, finds by itself a bound no smaller than any error verify observes, and refuses
// a script whose mirror is not L_impl.
#include "compiler/driver/compile.h"
#include "sim/verify/certificate.h"
#include "sim/verify/verify.h"
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <regex>

using namespace shiftlaw;
using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

fs::path compiled(const std::string& law, const std::string& name, const std::string& target) {
  CompileOptions o;
  o.target = target;
  fs::path dir = scratchDir("certificate-" + name) / "d";
  writeDesign(compileLaw(examplePath(law), o), dir.string());
  return dir;
}

} // namespace

TEST(Certificate, GappaProvesThePendulumsBoundAndNotHalfOfIt) {
  fs::path dir = compiled("pendulum.law", "pendulum", "ice40up5k");
  ASSERT_TRUE(fs::exists(dir / "pendulum.g"));
  sim::GappaCheck g =
      sim::checkGappaCertificate(dir / "pendulum.g", dir.parent_path() / "g", {.halved = true});
  ASSERT_TRUE(g.ran()) << g.skipped;
  EXPECT_TRUE(g.proved);
  EXPECT_EQ(g.halvedRejected, true);
  EXPECT_TRUE(g.mirrorMismatch.empty()) << g.mirrorMismatch;
  ASSERT_EQ(g.outputs, std::vector<std::string>{"u"});
  auto report = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "report.json"));
  EXPECT_DOUBLE_EQ(g.compilerBounds[0], report["error_bound"].get<double>());
}

// Every polynomial example: whatever Gappa proves by itself bounds every error verify sees (two
// independent tools agree), and a halved bound is never proved.
TEST(Certificate, GappasOwnBoundCoversEveryObservedError) {
  for (const char* law : {"pendulum_student.law", "thesis_xyz.law", "wide_ports.law"}) {
    SCOPED_TRACE(law);
    fs::path dir = compiled(law, std::string("own-") + law, "ice40up5k");
    sim::VerifyOptions o;
    o.vectors = 20000;
    o.search = 200000;
    o.certificateHalved = true;
    sim::VerifyResult r = sim::verifyDesign(dir.string(), o);
    ASSERT_TRUE(r.passed) << r.failure;
    ASSERT_TRUE(r.certificate && r.certificate->ran());
    const sim::GappaCheck& g = *r.certificate;
    EXPECT_EQ(g.halvedRejected, true);
    EXPECT_TRUE(g.mirrorMismatch.empty());
    ASSERT_EQ(g.gappaBounds.size(), 1u);
    EXPECT_GE(g.gappaBounds[0], std::max(r.maxObservedError, r.searchedError));
    EXPECT_LT(g.worstRatio(), 4.0); // the same order as the compiler's; docs say how close
  }
}

// The claim is decided by comparing Gappa's enclosure with the stated bound exactly: the
// pendulum's enclosure is its bound to the last bit, so one unit less in the mantissa is not
// proved, and verify, not being asked for the halved claim, runs gappa once.
TEST(Certificate, TheClaimIsComparedToTheLastBit) {
  fs::path dir = compiled("pendulum.law", "last-bit", "ice40up5k");
  std::string script = shiftlaw::testing::readFile(dir / "pendulum.g");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(script, m, std::regex(R"(L_u\| <= ([0-9]+)b(-?[0-9]+))")));
  sim::GappaCheck stated = sim::checkGappaCertificate(dir / "pendulum.g", dir.parent_path() / "g");
  ASSERT_TRUE(stated.proved);
  EXPECT_FALSE(stated.halvedRejected.has_value());
  long long mantissa = std::stoll(m[1].str());
  EXPECT_DOUBLE_EQ(stated.gappaBounds[0], std::ldexp(double(mantissa), std::stoi(m[2].str())));
  std::string less = script;
  less.replace(static_cast<size_t>(m.position(1)), m.length(1), std::to_string(mantissa - 1));
  std::ofstream(dir / "pendulum.g") << less;
  sim::GappaCheck tighter = sim::checkGappaCertificate(dir / "pendulum.g", dir.parent_path() / "g");
  EXPECT_FALSE(tighter.proved);
  EXPECT_EQ(tighter.gappaBounds, stated.gappaBounds);
  EXPECT_GT(tighter.worstRatio(), 1.0);
}

TEST(Certificate, AMirrorThatIsNotTheLawIsRefused) {
  fs::path dir = compiled("pendulum.law", "tampered", "ice40up5k");
  // L_impl with one coefficient changed: the datapath no longer implements it.
  std::string script = shiftlaw::testing::readFile(dir / "pendulum.g");
  std::string tampered =
      std::regex_replace(script, std::regex(R"(\(-5/4\) \* w_q)"), "(-9/8) * w_q");
  ASSERT_NE(tampered, script);
  std::ofstream(dir / "pendulum.g") << tampered;
  sim::VerifyOptions o;
  o.vectors = 1000;
  o.search = 0;
  sim::VerifyResult r = sim::verifyDesign(dir.string(), o);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.failure.find("is not L_impl"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("not trivially equal"), std::string::npos) << r.failure;
}

TEST(Certificate, FunctionsAreNotModelledAndSaySo) {
  fs::path dir = compiled("functions.law", "functions", "ice40up5k");
  EXPECT_FALSE(fs::exists(dir / "functions.g"));
  auto report = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "report.json"));
  EXPECT_TRUE(report["certificate"]["gappa"].is_null());
  EXPECT_NE(report["certificate"]["skipped"].get<std::string>().find("sin, cos or tanh"),
            std::string::npos);
}
