#include "support/shared_object.h"

#include "support/diagnostics.h"
#include "support/hash.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>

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
  explicit FileLock(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT, 0644)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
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
  if (const char* d = env("SHIFTLAW_CACHE_DIR")) return d;
  if (const char* d = env("XDG_CACHE_HOME")) return fs::path(d) / "shiftlaw";
  if (const char* d = env("HOME")) return fs::path(d) / ".cache" / "shiftlaw";
  return fs::temp_directory_path() / "shiftlaw-cache";
}

} // namespace shiftlaw
