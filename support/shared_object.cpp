#include "support/shared_object.h"

#include "support/diagnostics.h"
#include "support/hash.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace shiftlaw {

namespace fs = std::filesystem;

SharedObject::SharedObject(void* handle, fs::path path) : handle_(handle), path_(std::move(path)) {}

std::shared_ptr<SharedObject> SharedObject::open(const fs::path& path) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    userError(nullptr, {}, "E-build", fmt::format("cannot load {}: {}", path.string(), dlerror()));
  return std::shared_ptr<SharedObject>(new SharedObject(handle, path));
}

SharedObject::~SharedObject() {
  dlclose(handle_);
}

void* SharedObject::symbol(const char* name) const {
  void* s = dlsym(handle_, name);
  if (!s) userError(nullptr, {}, "E-build", fmt::format("{} lacks {}", path_.string(), name));
  return s;
}

namespace {

/// An exclusive flock on `path` for the holder's lifetime. Each holder opens the file itself,
/// and flock locks belong to the open file, so this serialises threads of one process as well
/// as processes; builds of different entries (one may need another) never wait on each other.
class FileLock {
public:
  /// O_CLOEXEC: a tool the builder starts must not inherit (and so hold) the lock.
  explicit FileLock(const fs::path& path)
      : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    int rc = fd_ < 0 ? -1 : 0;
    if (fd_ >= 0)
      while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
      }
    if (rc != 0)
      userError(nullptr, {}, "E-io",
                fmt::format("cannot lock the build cache entry '{}': {}", path.string(),
                            std::strerror(errno)));
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_); // releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

private:
  int fd_;
};

void createDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    userError(nullptr, {}, "E-io",
              fmt::format("cannot create the build cache '{}': {}", dir.string(), ec.message()));
}

} // namespace

fs::path cachedBuild(const fs::path& root, std::string_view key, const std::string& product,
                     const std::function<void(const BuildSite&)>& build) {
  fs::path dir = fs::absolute(root / contentHashHex(key));
  fs::path out = dir / product;
  if (fs::exists(out)) return out;
  createDirectories(dir);
  FileLock lock(dir / ".lock");
  if (fs::exists(out)) return out; // another process built it while we waited
  BuildSite site{dir, dir / (product + ".tmp")};
  fs::remove(site.output);
  build(site);
  fs::rename(site.output, out);
  return out;
}

fs::path sharedCacheRoot() {
  auto env = [](const char* name) -> const char* {
    const char* v = std::getenv(name);
    return v && *v ? v : nullptr;
  };
  // An explicit SHIFTLAW_CACHE_DIR is used as given (its errors are the user's to see); a home
  // that cannot be written (a CI container's HOME=/nonexistent) falls back to the temporary
  // directory, so verify and cosim work wherever they did before the cache existed.
  if (const char* d = env("SHIFTLAW_CACHE_DIR")) return d;
  std::vector<fs::path> candidates;
  if (const char* d = env("XDG_CACHE_HOME")) candidates.push_back(fs::path(d) / "shiftlaw");
  if (const char* d = env("HOME")) candidates.push_back(fs::path(d) / ".cache" / "shiftlaw");
  for (const fs::path& c : candidates) {
    std::error_code ec;
    fs::create_directories(c, ec);
    if (!ec && ::access(c.c_str(), W_OK) == 0) return c;
  }
  return fs::temp_directory_path() / fmt::format("shiftlaw-cache-{}", ::getuid());
}

} // namespace shiftlaw
