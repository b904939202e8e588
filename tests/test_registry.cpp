// The pass registry: one table that the compile driver, --print-after, the golden IR tests and
// docs/passes.md all follow. A new pass is one row: TrivialPassIsOneRow adds one here.
#include "compiler/driver/compile.h"
#include "compiler/passes/registry.h"
#include "support/diagnostics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include <regex>
#include <set>
#include <sstream>

using namespace shiftlaw;
using namespace shiftlaw::passes;
namespace fs = std::filesystem;

namespace {

const fs::path kRoot = SHIFTLAW_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A module before infer-widths, with two multiplies: the start of the Finish phase.
ir::Module lowered() {
  return ir::parseModule(R"(module @t {
  port input "x" : fix<8,4> in [-8, 127/16]
  port input "y" : fix<8,4> in [-8, 127/16]
  port output "u" : fix<18,8> in [-512, 511]
  stage const-muls-lowered
  %0 = input "x" : fix<8,4>
  %1 = input "y" : fix<8,4>
  %2 = mul %0, %1 : fix<?,8>
  %3 = mul %0, %0 : fix<?,8>
  %4 = add %2, %3 : fix<?,8>
  %5 = sat %4, -131072, 130816 : fix<?,8>  // u
  output "u" %5
}
)");
}

TEST(Registry, NamesAreUniqueAndLowerRowsComeFirst) {
  const auto& table = passRegistry();
  std::set<std::string> names;
  bool finishing = false;
  for (const auto& p : table) {
    EXPECT_TRUE(names.insert(p.name).second) << "two rows named " << p.name;
    // The precision search runs a prefix: no Lower row may follow a Finish row.
    if (p.phase == Phase::Finish) finishing = true;
    EXPECT_FALSE(finishing && p.phase == Phase::Lower) << p.name << " is a Lower row after Finish";
    EXPECT_FALSE(p.summary.empty()) << p.name;
    std::string first = p.file.substr(0, p.file.find(','));
    EXPECT_TRUE(fs::exists(kRoot / "compiler" / "passes" / first)) << p.name << ": " << first;
  }
  EXPECT_EQ(passNames().size(), table.size());
}

TEST(Registry, EveryOptionSetsWhatItReads) {
  for (const auto& p : passRegistry())
    for (const auto& param : p.params) {
      PassOptions o;
      long v = param.get(o) + 3;
      setPassOption(p, o, fmt::format("{}={}", param.key, v));
      EXPECT_EQ(param.get(o) != 0, v != 0) << p.name << " " << param.key;
      if (std::string(param.key) != "pre-add-into-mul")
        EXPECT_EQ(param.get(o), v) << p.name << " " << param.key;
    }
  const PassInfo& narrow = *findPass(passRegistry(), "narrow-mul-operands");
  PassOptions o;
  EXPECT_THROW(setPassOption(narrow, o, "width-c=3"), UserError);
  EXPECT_THROW(setPassOption(narrow, o, "width-a=3x"), UserError);
  EXPECT_THROW(setPassOption(narrow, o, "width-a"), UserError);
}

TEST(Registry, TheDocsListEveryPassInOrder) {
  std::string doc = read(kRoot / "docs" / "passes.md");
  std::regex row(R"(\n\| `([a-z-]+)` \| ([^|]+) \| (exact|lossy) \| (lower|finish) \|)");
  std::vector<std::string> documented;
  for (std::sregex_iterator it(doc.begin(), doc.end(), row), end; it != end; ++it) {
    std::string name = (*it)[1];
    documented.push_back(name);
    const PassInfo* p = findPass(passRegistry(), name);
    ASSERT_NE(p, nullptr) << "docs/passes.md lists '" << name << "', which is not in the registry";
    EXPECT_EQ(std::string((*it)[2]), p->file) << name;
    EXPECT_EQ((*it)[3] == "exact", p->exact) << name;
    EXPECT_EQ((*it)[4] == "lower", p->phase == Phase::Lower) << name;
    for (const auto& param : p->params)
      EXPECT_NE(doc.find(fmt::format("`{}`", param.key)), std::string::npos)
          << name << "'s option " << param.key << " is not in docs/passes.md";
  }
  EXPECT_EQ(documented, passNames());
}

TEST(Registry, PrintAfterTakesTheRegistrysNames) {
  CompileOptions o;
  std::ostringstream log;
  o.log = &log;
  o.printAfter = {"schedule-dsp"};
  o.dsp = 1;
  compileLawText("t.law", "input x in [-1, 1]\noutput u in [-2, 2]\nu = x*x + 0.5*x\n", o);
  EXPECT_NE(log.str().find("// ----- IR after schedule-dsp -----"), std::string::npos);
  EXPECT_NE(log.str().find("{step 1, dsp 0}"), std::string::npos) << log.str();
  o.printAfter = {"no-such-pass"};
  try {
    compileLawText("t.law", "input x in [-1, 1]\noutput u in [-2, 2]\nu = x\n", o);
    FAIL() << "an unknown pass name was accepted";
  } catch (const UserError& e) {
    for (const auto& p : passRegistry())
      EXPECT_NE(std::string(e.what()).find(p.name), std::string::npos) << e.what();
  }
}

// Adding a pass: the function (here, in this file) and one row. The runner verifies it,
// prints it, times it and records it like every other pass.
TEST(Registry, TrivialPassIsOneRow) {
  std::vector<PassInfo> table = passRegistry();
  auto at = std::find_if(table.begin(), table.end(),
                         [](const PassInfo& p) { return p.name == "infer-widths"; });
  table.insert(at + 1,
               PassInfo{"identity",
                        "test_registry.cpp",
                        true,
                        Phase::Finish,
                        "changes nothing",
                        [](const PassOptions&) { return true; },
                        [](const ir::Module& m, const PassOptions&, PassStats&) { return m; },
                        {}});
  PassOptions options;
  PassStats stats;
  std::ostringstream log;
  std::vector<PassRecord> records;
  PassWatch watch;
  watch.printAfter = {"identity"};
  watch.log = &log;
  watch.records = &records;
  ir::Module m = runPasses(table, Phase::Finish, lowered(), options, stats, watch);
  std::vector<std::string> ran;
  for (const auto& r : records)
    ran.push_back(r.name);
  EXPECT_EQ(ran, (std::vector<std::string>{"infer-widths", "identity", "pipeline"}));
  EXPECT_NE(log.str().find("// ----- IR after identity (unchanged) -----"), std::string::npos)
      << log.str();
  EXPECT_TRUE(m.stage.pipelined);
  EXPECT_GT(stats.latency, 1);
}

// The runner verifies after every pass, the new one included: a pass that breaks an invariant
// (a register before the pipeline) is caught with its name.
TEST(Registry, TheVerifierNamesABrokenPass) {
  std::vector<PassInfo> table = passRegistry();
  table.insert(table.begin() + 1, PassInfo{"add-early-register",
                                           "test_registry.cpp",
                                           true,
                                           Phase::Finish,
                                           "breaks",
                                           [](const PassOptions&) { return true; },
                                           [](const ir::Module& m, const PassOptions&, PassStats&) {
                                             ir::Module out = m;
                                             ir::Builder b(out);
                                             b.reg(ir::ValueId{0});
                                             return out;
                                           },
                                           {}});
  PassOptions options;
  PassStats stats;
  PassWatch watch;
  try {
    runPasses(table, Phase::Finish, lowered(), options, stats, watch);
    FAIL() << "the broken pass went unnoticed";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("after pass 'add-early-register'"), std::string::npos)
        << e.what();
  }
}

} // namespace
