// The one build cache and loader (support/shared_object.h): what a failed, an interrupted and a
// concurrent build leave, where the shared cache lives, and how a missing symbol is reported.
#include "support/diagnostics.h"
#include "support/shared_object.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace shiftlaw;

namespace {

fs::path freshRoot(const std::string& name) {
  fs::path root = fs::temp_directory_path() / ("shiftlaw-test-cache-" + name);
  fs::remove_all(root);
  return root;
}

TEST(CachedBuild, AFailedBuildLeavesNoProductAndTheNextOneBuilds) {
  fs::path root = freshRoot("failed");
  auto failing = [](const BuildSite& site) {
    std::ofstream(site.output) << "half";
    throw std::runtime_error("the compiler died");
  };
  EXPECT_THROW(cachedBuild(root, "key", "product", failing), std::runtime_error);
  int builds = 0;
  auto working = [&](const BuildSite& site) {
    ++builds;
    EXPECT_EQ(site.output.parent_path(), site.dir);
    EXPECT_NE(site.output.filename(), "product"); // written beside it, renamed after
    std::ofstream(site.output) << "whole";
  };
  fs::path p = cachedBuild(root, "key", "product", working);
  EXPECT_EQ(p.filename(), "product");
  std::ifstream in(p);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "whole"); // not the failed build's half
  EXPECT_EQ(cachedBuild(root, "key", "product", working), p);
  EXPECT_EQ(builds, 1) << "a built entry is reused";
  EXPECT_NE(cachedBuild(root, "another key", "product", working), p);
  EXPECT_EQ(builds, 2);
  fs::remove_all(root);
}

TEST(CachedBuild, ThreadsThatAskAtOnceBuildAnEntryOnce) {
  fs::path root = freshRoot("threads");
  std::atomic<int> builds = 0;
  std::vector<std::thread> threads;
  std::vector<fs::path> got(8);
  for (size_t t = 0; t < got.size(); ++t)
    threads.emplace_back([&, t] {
      got[t] = cachedBuild(root, "shared", "product", [&](const BuildSite& site) {
        ++builds;
        std::this_thread::sleep_for(std::chrono::milliseconds(50)); // others arrive meanwhile
        std::ofstream(site.output) << "x";
      });
    });
  for (auto& th : threads)
    th.join();
  EXPECT_EQ(builds.load(), 1);
  for (const auto& p : got)
    EXPECT_EQ(p, got.front());
  fs::remove_all(root);
}

TEST(CachedBuild, ADirectoryThatCannotBeMadeIsAnIoError) {
  fs::path file = freshRoot("blocked");
  std::ofstream(file) << "a file where the cache's root should be";
  try {
    cachedBuild(file, "key", "product", [](const BuildSite&) {});
    FAIL() << "built under a file";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-io");
  }
  fs::remove(file);
}

/// Sets an environment variable for one scope.
class ScopedEnv {
public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? ::setenv(name, value, 1) : ::unsetenv(name);
  }
  ~ScopedEnv() { old_ ? ::setenv(name_, old_->c_str(), 1) : ::unsetenv(name_); }

private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(SharedCacheRoot, AnUnwritableHomeFallsBackToTheTemporaryDirectory) {
  ScopedEnv cache("SHIFTLAW_CACHE_DIR", nullptr), xdg("XDG_CACHE_HOME", nullptr),
      home("HOME", "/proc/no-such-home");
  fs::path root = sharedCacheRoot();
  EXPECT_EQ(root.parent_path(), fs::temp_directory_path()) << root;
  {
    ScopedEnv explicitDir("SHIFTLAW_CACHE_DIR", "/somewhere/else");
    EXPECT_EQ(sharedCacheRoot(), fs::path("/somewhere/else")); // as given
  }
  fs::path writable = freshRoot("home");
  ScopedEnv realHome("HOME", writable.c_str());
  EXPECT_EQ(sharedCacheRoot(), writable / ".cache" / "shiftlaw");
  fs::remove_all(writable);
}

TEST(SharedObject, AMissingSymbolIsABuildError) {
  auto libc = SharedObject::open("libc.so.6");
  EXPECT_NE(libc->symbol("strlen"), nullptr);
  try {
    libc->symbol("shiftlaw_no_such_symbol");
    FAIL() << "found a symbol that does not exist";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-build");
    EXPECT_NE(std::string(e.what()).find("shiftlaw_no_such_symbol"), std::string::npos);
  }
  EXPECT_THROW(SharedObject::open("/no/such/library.so"), UserError);
}

} // namespace
