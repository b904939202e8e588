// Names in generated code: no law, file name or --top can produce a Verilog or C identifier that
// is a keyword or that collides with another, over the whole keyword table (the class of
// `module module (`), including the names the backend derives (n_sum, n_ppIJ, p_r, state, ...).
#include "compiler/driver/compile.h"
#include "compiler/law/identifiers.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <sstream>

using namespace shiftlaw;

namespace {

/// The first capture of `decl` on every line of `text` that matches it.
std::vector<std::string> declared(const std::string& text, const std::regex& decl) {
  std::vector<std::string> names;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, decl)) names.push_back(m[1]);
  }
  return names;
}

/// Every identifier the Verilog declares: ports, wires and regs.
std::vector<std::string> declaredVerilog(const std::string& v) {
  return declared(
      v, std::regex(
             R"(^\s*(?:input|output)?\s*(?:wire|reg)\s+(?:signed\s+)?(?:\[[^\]]*\]\s*)?(\w+))"));
}

/// Every variable the C model declares.
std::vector<std::string> declaredC(const std::string& c) {
  return declared(c, std::regex(R"(^\s*const int64_t (\w+) =)"));
}

void expectCleanNames(const CompiledDesign& d, const std::string& what) {
  std::vector<std::string> v = declaredVerilog(d.verilog);
  ASSERT_GT(v.size(), 4u) << what;
  std::set<std::string> seen;
  for (const auto& n : v) {
    EXPECT_FALSE(isTargetKeyword(n)) << what << ": Verilog declares keyword '" << n << "'";
    EXPECT_TRUE(seen.insert(n).second) << what << ": Verilog declares '" << n << "' twice";
  }
  EXPECT_FALSE(isTargetKeyword(d.top)) << what;
  for (const auto& n : declaredC(d.cSource))
    EXPECT_FALSE(isTargetKeyword(n)) << what << ": C declares keyword '" << n << "'";
}

std::string errorCode(const std::string& name, const std::string& text, CompileOptions o = {}) {
  try {
    compileLawText(name, text, o);
  } catch (const UserError& e) {
    return e.code();
  }
  return "";
}

TEST(Names, NoKeywordIsAModuleName) {
  const std::string law = "input x in [-1, 1]\noutput u in [-1, 1]\nu = x / 2\n";
  for (const std::string& w : targetKeywords()) {
    CompileOptions o;
    o.top = w;
    bool validIdentifier = std::regex_match(w, std::regex("[A-Za-z_][A-Za-z0-9_]*"));
    if (!validIdentifier) continue;
    EXPECT_EQ(errorCode("x.law", law, o), "E-usage") << "--top " << w;
    // From the file name: renamed, never a keyword.
    CompiledDesign d = compileLawText(w + ".law", law, {});
    EXPECT_EQ(d.top, w + "_law");
    EXPECT_NE(d.verilog.find("module " + w + "_law ("), std::string::npos);
  }
}

TEST(Names, NoKeywordIsAPortName) {
  for (const std::string& w : targetKeywords()) {
    if (!std::regex_match(w, std::regex("[A-Za-z_][A-Za-z0-9_]*"))) continue;
    if (w == "input" || w == "output" || w == "let" || w == "in" || w == "fix")
      continue; // law syntax
    std::string in = "input " + w + " in [-1, 1]\noutput u in [-1, 1]\nu = " + w + " / 2\n";
    std::string out = "input x in [-1, 1]\noutput " + w + " in [-1, 1]\n" + w + " = x / 2\n";
    EXPECT_EQ(errorCode("p.law", in), "E-reserved-name") << "input " << w;
    EXPECT_EQ(errorCode("p.law", out), "E-reserved-name") << "output " << w;
  }
  for (const char* fixed : {"clk", "rst", "in_valid", "state", "out_valid_r", "dsp0_a", "dsp12_p"})
    EXPECT_EQ(errorCode("p.law", std::string("input ") + fixed +
                                     " in [-1, 1]\noutput u in [-1, 1]\nu = " + fixed + "\n"),
              "E-reserved-name")
        << fixed;
}

TEST(Names, KeywordLetsBecomeCleanSignals) {
  // A let may be called anything; its signal is renamed where it would collide.
  std::string body;
  int k = 0;
  for (const std::string& w : targetKeywords()) {
    if (!std::regex_match(w, std::regex("[A-Za-z_][A-Za-z0-9_]*")) || w == "input" ||
        w == "output" || w == "let" || w == "in" || w == "fix")
      continue;
    body += "let " + w + " = (x - " + std::to_string(++k) + "/1000) / 3\n";
  }
  std::string sum = "u = 2^-10 * (0";
  for (const std::string& w : targetKeywords())
    if (body.find("let " + w + " ") != std::string::npos) sum += " + " + w + "*y";
  std::string law =
      "input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-2, 2]\n" + body + sum + ")\n";
  expectCleanNames(compileLawText("lets.law", law, {}), "keyword lets");
}

TEST(Names, DerivedNamesNeverCollide) {
  // Lets named like the backend's derived signals: an output's register (u_r, with --dsp), an
  // offset rounding's sum (t7_sum), partial products (p_pp00), an input's register (x_q).
  std::string law =
      "input x in [-4, 4]\ninput y in [-4, 4]\noutput u in [-8, 8]\noutput v in [-8, 8]\n"
      "let u_r = (x - 0.1) / 3\nlet x_q = (y + 0.3) / 5\nlet t7_sum = (x + y - 0.7) / 7\n"
      "let u_pp00 = (x - y + 0.2) / 9\n"
      "u = u_r * x_q + t7_sum * u_pp00 + x * y\nv = u_r * y - x_q * x + t7_sum\n";
  for (const char* target : {"generic", "ice40up5k"})
    for (int dsp : {0, 1, 2}) {
      CompileOptions o;
      o.target = target;
      if (dsp > 0) o.dsp = dsp;
      o.maxError = 0.01;
      expectCleanNames(compileLawText("derived.law", law, o),
                       std::string(target) + " dsp " + std::to_string(dsp));
    }
}

} // namespace
