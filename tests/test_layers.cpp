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

/// A library of CMakeLists.txt: the directories its sources are in, the project libraries it
/// links, and its source files.
struct Library {
  std::set<std::string> dirs, links, sources;
};

/// The project's libraries (shiftlaw_*) as CMakeLists.txt declares them; GLOB variables
/// (file(GLOB var ... dir/*.cpp)) stand for their directory's files.
std::map<std::string, Library>
cmakeLibraries(const std::map<std::string, std::set<std::string>>& table) {
  std::ifstream in(kRoot / "CMakeLists.txt");
  std::stringstream text;
  text << in.rdbuf();
  std::string cmake = text.str();
  std::map<std::string, std::string> globs;
  std::regex glob(R"(file\(GLOB (\w+)[^)]*?([a-z_/]+)/\*\.cpp\))");
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), glob), end; it != end; ++it)
    globs[(*it)[1]] = (*it)[2];
  std::map<std::string, Library> libs;
  std::regex lib(R"(add_library\((shiftlaw_\w+)([^)]*)\))"),
      link(R"(target_link_libraries\((shiftlaw_\w+) (?:PUBLIC|PRIVATE)([^)]*)\))"),
      token(R"([^\s]+)");
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), lib), end; it != end; ++it) {
    Library& l = libs[(*it)[1]];
    std::string body = (*it)[2];
    for (std::sregex_iterator t(body.begin(), body.end(), token); t != end; ++t) {
      std::string tok = (*t)[0];
      if (tok.size() > 3 && tok.front() == '$' && tok[1] == '{') {
        std::string var = tok.substr(2, tok.size() - 3);
        if (!globs.count(var)) continue; // generated sources (the embedded templates)
        l.dirs.insert(owner(table, globs[var] + "/x.cpp"));
        for (const auto& e : fs::directory_iterator(kRoot / globs[var]))
          if (e.path().extension() == ".cpp")
            l.sources.insert(globs[var] + "/" + e.path().filename().string());
      } else if (tok.size() > 4 && tok.substr(tok.size() - 4) == ".cpp") {
        l.sources.insert(tok);
        std::string dir = owner(table, tok);
        if (!dir.empty()) l.dirs.insert(dir);
      }
    }
  }
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), link), end; it != end; ++it) {
    std::string body = (*it)[2];
    for (std::sregex_iterator t(body.begin(), body.end(), token); t != end; ++t)
      if (std::string tok = (*t)[0]; tok.rfind("shiftlaw_", 0) == 0)
        libs[(*it)[1]].links.insert(tok);
  }
  return libs;
}

// The libraries are the layers: a library links only libraries its layers may use, and every
// include that crosses libraries is backed by a link (directly or through one it links).
TEST(Layers, TheLibrariesLinkAsTheTableAllows) {
  auto table = layerTable();
  auto libs = cmakeLibraries(table);
  ASSERT_GE(libs.size(), 8u) << "CMakeLists.txt's libraries were not found";
  for (const auto& [name, l] : libs) {
    EXPECT_FALSE(l.dirs.empty()) << name << " has no sources in the table's directories";
    for (const auto& other : l.links) {
      ASSERT_TRUE(libs.count(other)) << name << " links " << other << ", not a library here";
      bool allowed = false;
      for (const auto& a : l.dirs)
        for (const auto& b : libs[other].dirs)
          allowed |= a == b || table[a].count(b);
      EXPECT_TRUE(allowed) << name << " links " << other
                           << " but none of its layers may depend on that one's";
    }
  }
  auto reachable = [&](const std::string& from) {
    std::set<std::string> seen{from};
    std::vector<std::string> todo{from};
    while (!todo.empty()) {
      std::string n = todo.back();
      todo.pop_back();
      for (const auto& next : libs[n].links)
        if (seen.insert(next).second) todo.push_back(next);
    }
    return seen;
  };
  std::map<std::string, std::string> libraryOf; // source file -> its library
  for (const auto& [name, l] : libs)
    for (const auto& src : l.sources)
      libraryOf[src] = name;
  for (const auto& inc : projectIncludes(table)) {
    auto it = libraryOf.find(inc.file);
    if (it == libraryOf.end()) continue; // a header, or a file outside the libraries
    std::string to = owner(table, inc.header);
    if (to.empty() || libs[it->second].dirs.count(to)) continue;
    std::set<std::string> linked = reachable(it->second);
    bool backed = false;
    for (const auto& [name, l] : libs)
      backed |= l.dirs.count(to) && linked.count(name);
    EXPECT_TRUE(backed) << inc.file << " (" << it->second << ") includes " << inc.header
                        << ", whose library it does not link";
  }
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
  EXPECT_EQ(filesContaining("verilated.cpp\""), (Files{"sim/rtl/verilator_build.cpp"}))
      << "Verilator's runtime is built in one place, once per installation";
  for (const char* compare : {"family ==", "family !=", "family == \"", "\"ice40\" =="})
    for (const auto& f : filesContaining(compare))
      EXPECT_EQ(f.rfind("compiler/targets/", 0), 0u)
          << f << " compares a target family: give the target a capability instead";
}

} // namespace
