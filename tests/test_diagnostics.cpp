// Golden diagnostics: every file in tests/diagnostics/ is malformed in one way, and its first
// line says where and how the compiler must reject it:
//   # expect: LINE:COL E-code message substring
// The test checks the file:line:col prefix, the code, the message, and that the caret sits
// under the named column.
#include "compiler/driver/compile.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace shiftlaw;
namespace fs = std::filesystem;

namespace {

struct Expectation {
  int line = 0, col = 0;
  std::string code, message;
};

Expectation parseExpectation(const std::string& text) {
  std::istringstream in(text.substr(0, text.find('\n')));
  std::string hash, word, where;
  in >> hash >> word >> where;
  Expectation e;
  std::sscanf(where.c_str(), "%d:%d", &e.line, &e.col);
  in >> e.code;
  std::getline(in, e.message);
  e.message.erase(0, e.message.find_first_not_of(' '));
  return e;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Diagnostics : public ::testing::TestWithParam<std::string> {};

TEST_P(Diagnostics, RejectedWithLocationCodeAndCaret) {
  fs::path path = fs::path(SHIFTLAW_SOURCE_DIR) / "tests" / "diagnostics" / GetParam();
  std::string text = read(path);
  Expectation want = parseExpectation(text);
  ASSERT_GT(want.line, 0) << "bad expectation line in " << path;
  try {
    compileLawText(GetParam(), text, CompileOptions{});
    FAIL() << "accepted a malformed law";
  } catch (const UserError& e) {
    std::string msg = e.what();
    std::string prefix =
        GetParam() + ":" + std::to_string(want.line) + ":" + std::to_string(want.col) + ": error: ";
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
    EXPECT_EQ(e.code(), want.code) << msg;
    EXPECT_NE(msg.find(want.message), std::string::npos) << msg;
    // Third line: " N | " + spaces + '^' at the column.
    std::istringstream lines(msg);
    std::string l1, l2, l3;
    std::getline(lines, l1);
    std::getline(lines, l2);
    std::getline(lines, l3);
    size_t bar = l3.find('|');
    ASSERT_NE(bar, std::string::npos) << msg;
    EXPECT_EQ(l3.find('^'), bar + 2 + static_cast<size_t>(want.col - 1)) << msg;
  }
}

std::vector<std::string> diagnosticFiles() {
  std::vector<std::string> files;
  for (const auto& e :
       fs::directory_iterator(fs::path(SHIFTLAW_SOURCE_DIR) / "tests" / "diagnostics"))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

INSTANTIATE_TEST_SUITE_P(Golden, Diagnostics, ::testing::ValuesIn(diagnosticFiles()),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.find('.'));
                           return n;
                         });

CompileOptions seedOptions(const std::string& variant = "") {
  CompileOptions o;
  o.frontend.dialect = Dialect::Seed;
  o.frontend.variant = variant;
  o.frontend.inputs = "x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8]";
  o.frontend.outputs = "u0=[-2,2]";
  return o;
}

TEST(DialectErrors, SeedUnknownVariantListsTheAvailableOnes) {
  std::string text = "Variant: a\n  -- Quantized Equations --\n    Eq 0: (1.00000 * x)\n";
  try {
    compileLawText("t.seed", text, seedOptions("b"));
    FAIL();
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-seed");
    EXPECT_NE(std::string(e.what()).find("no variant 'b' (the file has: a)"), std::string::npos)
        << e.what();
  }
}

TEST(DialectErrors, SpecErrorsPointIntoTheOption) {
  CompileOptions o = seedOptions();
  o.frontend.inputs = "x=[-3.1,0.5],y=[2.9,-2.7],z=[-3.8,3.8]";
  std::string text = "Variant: a\n  -- Quantized Equations --\n    Eq 0: (1.00000 * x) + (1.00000 "
                     "* y) + (1.00000 * z)\n";
  try {
    compileLawText("t.seed", text, o);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--inputs:1:16: error: range of 'y' is empty", 0), 0u)
        << e.what();
  }
}

TEST(DialectErrors, PySindyNeedsRanges) {
  CompileOptions o;
  o.frontend.dialect = Dialect::PySindy;
  EXPECT_THROW(compileLawText("t.txt", "(x0)' = 1.000 x0\n", o), UserError);
}

TEST(Robustness, DeepNestingIsRejectedNotOverflowed) {
  std::string text = "input x in [-1, 1]\noutput u in [-1, 1]\nu = " + std::string(100000, '(') +
                     "x" + std::string(100000, ')') + "\n";
  try {
    compileLawText("deep.law", text, CompileOptions{});
    FAIL();
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-nesting");
  }
  std::string minus =
      "input x in [-1, 1]\noutput u in [-1, 1]\nu = " + std::string(100000, '-') + "x\n";
  EXPECT_THROW(compileLawText("minus.law", minus, CompileOptions{}), UserError);
}

TEST(Robustness, HugeFlatSumCompiles) {
  // 100,000 terms in one expression: a wide tree, folded without deep recursion.
  std::string text = "input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-1, 1]\nu = 0";
  for (int i = 0; i < 100000; ++i)
    text += i % 2 ? " + 0.00001*x" : " - 0.00001*y";
  CompiledDesign d = compileLawText("huge.law", text + "\n", CompileOptions{});
  EXPECT_EQ(d.module.outputs.size(), 1u);
}

TEST(Robustness, LongLetChainIsRefusedAtItsLimit) {
  // The documented let depth (500, docs/law-format.md; tests/test_limits.cpp checks it exactly):
  // a 100,000-deep chain is refused at let 501, at once, not compiled for seconds.
  std::string text = "input x in [-1, 1]\noutput u in [-1, 1]\nlet a0 = x\n";
  for (int i = 1; i < 100000; ++i)
    text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + "\n";
  text += "u = a99999\n";
  try {
    compileLawText("chain.law", text, CompileOptions{});
    ADD_FAILURE() << "a 100,000-deep let chain compiled";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-nesting");
    EXPECT_NE(std::string(e.what()).find("chain.law:503:5"), std::string::npos) << e.what();
  }
}

TEST(Robustness, BinaryGarbageIsRejected) {
  std::string text = "input x in [-1, 1]\n\x01\xff\x80 output";
  EXPECT_THROW(compileLawText("bin.law", text, CompileOptions{}), UserError);
}

} // namespace
