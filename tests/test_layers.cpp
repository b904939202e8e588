// The layer table of docs/architecture.md, checked against every #include in the tree.
//
// Each row names a directory and the directories it may include; a file belongs to the
// longest directory that prefixes its path (sim/plants belongs to sim). An include of a
// project header outside the file's own directory must be in its row. The rules the issue
// tracker fixed for good are asserted on their own, so loosening the table cannot undo them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = SHIFTLAW_SOURCE_DIR;

/// directory -> the directories it may include, from the "depends on" column.
std::map<std::string, std::set<std::string>> layerTable() {
  std::ifstream in(kRoot / "docs" / "architecture.md");
  std::map<std::string, std::set<std::string>> table;
  std::regex row(R"(^\| `([a-z/_]+)` \|.*\| ([^|]*) \|\s*$)"), name("`([a-z/_]+)`");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    std::set<std::string>& deps = table[m[1]];
    std::string column = m[2];
    for (std::sregex_iterator it(column.begin(), column.end(), name), end; it != end; ++it)
      deps.insert((*it)[1]);
  }
  return table;
}

std::string owner(const std::map<std::string, std::set<std::string>>& table,
                  const std::string& path) {
  std::string best;
  for (const auto& [dir, deps] : table)
    if ((path == dir || path.rfind(dir + "/", 0) == 0) && dir.size() > best.size()) best = dir;
  return best;
}

struct Include {
  std::string file, header;
};

/// Every project include ("dir/file.h") of every source under the table's directories.
std::vector<Include> projectIncludes(const std::map<std::string, std::set<std::string>>& table) {
  std::vector<Include> out;
  std::regex include(R"re(^\s*#\s*include\s+"([^"]+)")re");
  for (const auto& e : fs::recursive_directory_iterator(kRoot)) {
    std::string rel = fs::relative(e.path(), kRoot).string();
    if (!e.is_regular_file() || rel.rfind("build", 0) == 0 || owner(table, rel).empty()) continue;
    std::string ext = e.path().extension().string();
    if (ext != ".cpp" && ext != ".h" && ext != ".def") continue;
    std::ifstream in(e.path());
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (std::regex_search(line, m, include)) out.push_back({rel, m[1]});
    }
  }
  return out;
}

TEST(Layers, TheTableIsReadable) {
  auto table = layerTable();
  for (const char* dir :
       {"support", "runtime", "compiler/law", "compiler/frontend", "compiler/ir",
        "compiler/targets", "compiler/passes", "compiler/backend", "compiler/driver", "sim",
        "synth", "trainer/rl", "trainer/sindy", "tools"})
    EXPECT_TRUE(table.count(dir)) << "docs/architecture.md has no row for " << dir;
  for (const auto& [dir, deps] : table)
    for (const auto& d : deps)
      EXPECT_TRUE(table.count(d)) << dir << " depends on '" << d << "', which has no row";
}

TEST(Layers, EveryIncludeIsAllowedByTheTable) {
  auto table = layerTable();
  auto includes = projectIncludes(table);
  ASSERT_GT(includes.size(), 300u) << "the scan found too few includes to be the whole tree";
  for (const auto& inc : includes) {
    std::string from = owner(table, inc.file), to = owner(table, inc.header);
    if (to.empty() || to == from) continue; // not a project header, or the file's own layer
    EXPECT_TRUE(table[from].count(to))
        << inc.file << " includes " << inc.header << ": " << from << " may not depend on " << to
        << " (docs/architecture.md, Layers)";
  }
}

TEST(Layers, TheFixedRulesHold) {
  auto table = layerTable();
  auto includes = projectIncludes(table);
  auto banned = [&](const std::string& from, const std::string& to) {
    for (const auto& inc : includes)
      if (owner(table, inc.file) == from && owner(table, inc.header) == to)
        ADD_FAILURE() << inc.file << " includes " << inc.header;
    EXPECT_FALSE(table[from].count(to)) << "the table lets " << from << " depend on " << to;
  };
  for (const char* lower : {"sim", "synth", "runtime", "trainer/rl", "support"})
    for (const char* upper : {"compiler/driver", "compiler/frontend"})
      banned(lower, upper);
  banned("compiler/backend", "compiler/passes");
  banned("compiler/frontend", "compiler/passes");
  banned("compiler/passes", "compiler/backend");
  // Nothing under compiler/ includes a layer above the compiler.
  for (const auto& [dir, deps] : table)
    if (dir.rfind("compiler/", 0) == 0)
      for (const char* upper : {"sim", "synth", "trainer/rl", "trainer/sindy", "tools"})
        banned(dir, upper);
  EXPECT_TRUE(table["support"].empty()) << "support depends on nothing";
  EXPECT_TRUE(table["runtime"].empty()) << "runtime depends on nothing";
}

/// Every source file outside build/ and tests/ whose text contains `needle`, relative paths.
std::set<std::string> filesContaining(const std::string& needle) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(kRoot)) {
    std::string rel = fs::relative(e.path(), kRoot).string();
    if (!e.is_regular_file() || rel.rfind("build", 0) == 0 || rel.rfind("tests/", 0) == 0 ||
        rel.rfind(".git", 0) == 0)
      continue;
    std::string ext = e.path().extension().string();
    if (ext != ".cpp" && ext != ".h") continue;
    std::ifstream in(e.path());
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().find(needle) != std::string::npos) out.insert(rel);
  }
  return out;
}

// Knowledge with one home: each of these lives in exactly the files named, so a second copy
// (or a behaviour keyed on a target's family name) fails here rather than in review.
TEST(Layers, SharedPiecesHaveOneHome) {
  using Files = std::set<std::string>;
  EXPECT_EQ(filesContaining("mpfr_init2"), (Files{"support/mpfr_real.h"}))
      << "one MPFR variable type (support/mpfr_real.h)";
  EXPECT_EQ(filesContaining("1099511628211"), (Files{"support/hash.h"}))
      << "one content hash (support/hash.h)";
  EXPECT_EQ(filesContaining("dlopen("), (Files{"support/shared_object.cpp"}))
      << "one loader of shared objects (support/shared_object.h)";
  EXPECT_EQ(filesContaining("verilated.cpp\""), (Files{"sim/verilator_build.cpp"}))
      << "Verilator's runtime is built in one place, once per installation";
  for (const char* compare : {"family ==", "family !=", "family == \"", "\"ice40\" =="})
    for (const auto& f : filesContaining(compare))
      EXPECT_EQ(f.rfind("compiler/targets/", 0), 0u)
          << f << " compares a target family: give the target a capability instead";
}

} // namespace
