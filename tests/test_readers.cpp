// The trainer's readers of user files, from text (the fuzz targets' entry points): the
// distiller's CSV (trainer/sindy/dataset.h) and policy.json (Policy::parse). Good files read
// as written; every bad one is a UserError whose message names the file and the problem.
// The "once" cases are bugs of the old readers (found by reading; the fuzzers found none since).
#include "support/diagnostics.h"
#include "trainer/rl/policy.h"
#include "trainer/sindy/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace {

using namespace shiftlaw;

/// The message of the UserError that parsing `text` throws ("" when it parses).
template <typename F> std::string rejection(F&& parse, const std::string& text) {
  try {
    parse(text);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

std::string csvError(const std::string& text) {
  return rejection([](const std::string& t) { sindy::parseCsv(SourceFile("d.csv", t)); }, text);
}

TEST(CsvReader, ReadsNamesAndNumbers) {
  sindy::Dataset d =
      sindy::parseCsv(SourceFile("d.csv", "episode,x,u\r\n0,1.5,-2\r\n\r\n1,+3,1e-3\r\n"));
  ASSERT_EQ(d.columns, (std::vector<std::string>{"episode", "x", "u"})); // CRLF: no '\r' kept
  ASSERT_EQ(d.values.rows(), 2);
  EXPECT_EQ(d.values(0, 1), 1.5);
  EXPECT_EQ(d.values(1, 1), 3);
  EXPECT_EQ(d.values(1, 2), 1e-3);
  EXPECT_EQ(d.column("u"), 2);
  EXPECT_EQ(d.column("v"), -1);
}

TEST(CsvReader, RejectsWithTheCellsLocation) {
  EXPECT_NE(csvError("").find("d.csv:1:1: error: empty CSV"), std::string::npos);
  EXPECT_NE(csvError("\n1\n").find("d.csv:1:1: error: the header line is empty"),
            std::string::npos);
  EXPECT_NE(csvError("x,,u\n1,2,3\n").find("d.csv:1:3: error: empty column name"),
            std::string::npos);
  EXPECT_NE(csvError("x,u\n").find("no data rows"), std::string::npos);
  EXPECT_NE(csvError("x,u\n1,2\n1,2,3\n").find("d.csv:3:5: error: 3 cells, the header has 2"),
            std::string::npos);
  EXPECT_NE(csvError("x,u\n1\n").find("d.csv:2:2: error: 1 cells, the header has 2"),
            std::string::npos);
  for (const char* cell : {"nan", "inf", "-inf", "1e999", "1 ", "0x", ""})
    EXPECT_NE(csvError(std::string("x,u\n1,") + cell + "\n").find("d.csv:2:3: error: '"),
              std::string::npos)
        << cell;
  // strtod stops at a NUL: the cell "1\0x" once read as 1.
  EXPECT_NE(csvError(std::string("x,u\n1,1\0x\n", 10)).find("is not a finite number"),
            std::string::npos);
}

std::string policyError(const std::string& text) {
  return rejection([](const std::string& t) { rl::Policy::parse(SourceFile("p.json", t)); }, text);
}

/// A valid linear pendulum policy (the DAgger test's teacher) with `field` replaced by `value`
/// (a JSON fragment) where the text has `"field": <default>`.
std::string linearPolicy(const std::string& field = "", const std::string& value = "") {
  std::string text =
      R"({"format": "shiftlaw-policy", "version": 1, "algo": "td3", "env": "pendulum",
 "head": "gaussian", "obs_size": 3, "act_size": 1, "action_scale": [2.0],
 "actor": {"inputs": 3, "hidden": [], "outputs": 1, "activation": "tanh",
           "params": [0, -10, -2, 0]},
 "normalizer": {"observations": true, "mean": [0, 0, 0], "var": [1, 1, 1], "count": 1,
                "clip": 10, "epsilon": 1e-8}})";
  if (field.empty()) return text;
  size_t at = text.find("\"" + field + "\": ");
  EXPECT_NE(at, std::string::npos) << field;
  size_t begin = at + field.size() + 4;
  size_t end = text[begin] == '[' ? text.find(']', begin) + 1 : text.find_first_of(",}", begin);
  return text.substr(0, begin) + value + text.substr(end);
}

TEST(PolicyReader, ReadsAndActs) {
  rl::Policy p = rl::Policy::parse(SourceFile("p.json", linearPolicy()));
  EXPECT_EQ(p.env, sim::EnvId::Pendulum);
  EXPECT_EQ(p.head, rl::Head::Gaussian);
  float obs[3] = {1, 0.1f, -0.2f};
  double torque = 0;
  p.plantAction(obs, &torque); // -10 * 0.1 - 2 * -0.2 = -0.6, clipped to [-2, 2] / 2 * 2
  EXPECT_NEAR(torque, -0.6, 1e-6);
}

TEST(PolicyReader, SyntaxErrorsHaveALocation) {
  std::string e = policyError("{\n  \"format\": shiftlaw\n}");
  EXPECT_NE(e.find("p.json:2:13: error: invalid JSON"), std::string::npos) << e;
  EXPECT_NE(policyError("[1e400]").find("p.json: error: invalid JSON: "), std::string::npos);
  EXPECT_NE(policyError("7").find("not a shiftlaw policy"), std::string::npos);
}

// Each case: the replaced field, its value, and what the message must say.
struct BadField {
  const char* field;
  const char* value;
  const char* says;
};

TEST(PolicyReader, RejectsEveryInconsistentField) {
  const BadField cases[] = {
      {"version", "3", "version 3"},
      {"env", "\"acrobot\"", "unknown env 'acrobot'"},
      {"head", "\"beta\"", "unknown head 'beta'"}, // once read as squashed
      {"head", "\"categorical\"", "actions are continuous"},
      {"obs_size", "1e300", "\"obs_size\" must be an integer"}, // once a float-to-int overflow
      {"obs_size", "4", "obs_size 4, but pendulum observes 3"},
      {"act_size", "9", "act_size 9, but pendulum has 1"}, // once wrote past act()'s buffer
      {"action_scale", "[0]", "action_scale[0] is 0"},
      {"action_scale", "[]", "\"action_scale\" has 0 numbers, expected 1"},
      {"inputs", "2", "actor.inputs 2, but obs_size is 3"},
      {"hidden", "[65536, 65536, 65536]", "4 actor parameters, the shape needs more than"},
      {"hidden", "[-1]", "\"actor.hidden[0]\" is -1"},
      {"outputs", "3", "actor.outputs 3 for act_size 1"},
      {"activation", "\"gelu\"", "unknown actor.activation 'gelu'"},
      {"params", "[0, 1, 2]", "3 actor parameters, the shape needs 4"},
      {"params", "[0, 1, 2, 1e39]", "\"actor.params[3]\" is 1e+39, not a finite float"},
      {"clip", "-1", "normalizer.clip is -1"},
      {"var", "[1, -1, 1]", "normalizer.var[1] is -1"},
      {"mean", "[0, 0]", "\"normalizer.mean\" has 2 numbers, expected 3"},
      {"observations", "1", "\"normalizer.observations\" must be true or false"},
      {"count", "\"many\"", "\"normalizer.count\" must be a number"},
  };
  for (const BadField& c : cases) {
    std::string e = policyError(linearPolicy(c.field, c.value));
    EXPECT_NE(e.find("p.json: error: "), std::string::npos)
        << c.field << " " << c.value << ": " << e;
    EXPECT_NE(e.find(c.says), std::string::npos) << c.field << " " << c.value << ": " << e;
    EXPECT_NE(e.find("[E-format]"), std::string::npos) << e;
  }
  std::string missing = policyError(R"({"format": "shiftlaw-policy", "version": 1})");
  EXPECT_NE(missing.find("missing \"algo\""), std::string::npos) << missing;
}

// The fuzz targets' seeds are real files: each must read (else the fuzzers start from
// rejections only).
TEST(ReaderSeeds, EverySeedReads) {
  namespace fs = std::filesystem;
  fs::path corpus = fs::path(SHIFTLAW_SOURCE_DIR) / "fuzz" / "corpus";
  int seen = 0;
  for (const auto& f : fs::directory_iterator(corpus / "csv")) {
    EXPECT_NO_THROW(sindy::readCsv(f.path().string())) << f.path();
    ++seen;
  }
  for (const auto& f : fs::directory_iterator(corpus / "policy")) {
    EXPECT_NO_THROW(rl::Policy::parse(SourceFile::load(f.path().string()))) << f.path();
    ++seen;
  }
  EXPECT_GE(seen, 10);
}

} // namespace
