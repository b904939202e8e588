// Code built at run time (a design's C model, its verilated model, Verilator's runtime) lives
// in a cache keyed by the hash of everything that went into it, and shared objects among it
// are loaded with dlopen. One implementation of both, for every such cache.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace shiftlaw {

/// A loaded shared object (dlopen, RTLD_NOW | RTLD_LOCAL); closed when the last owner goes.
class SharedObject {
public:
  /// Loads `path`; throws UserError (E-build) when it cannot be loaded.
  static std::shared_ptr<SharedObject> open(const std::filesystem::path& path);
  ~SharedObject();
  SharedObject(const SharedObject&) = delete;
  SharedObject& operator=(const SharedObject&) = delete;

  /// The named symbol; throws UserError (E-build) when the object does not define it.
  void* symbol(const char* name) const;
  /// symbol(name) as a function pointer of type F.
  template <typename F> F function(const char* name) const {
    return reinterpret_cast<F>(symbol(name));
  }
  const std::filesystem::path& path() const { return path_; }

private:
  SharedObject(void* handle, std::filesystem::path path);
  void* handle_;
  std::filesystem::path path_;
};

/// What a builder gets: a directory of its own to work in, and the file to produce there.
struct BuildSite {
  std::filesystem::path dir;    ///< the entry's directory (sources, objects, build.log)
  std::filesystem::path output; ///< write the product here; it is renamed into place after
};

/// root/<16 hex digits of contentHash(key)>/<product>, built first when it is not there. The
/// builder writes `site.output` (a temporary name beside the product); only a builder that
/// returns normally has it renamed to the product's name, so a failed or interrupted build
/// never leaves a product that looks whole. Builds of one entry from several threads or
/// processes at once are serialised by a lock file: the second finds the product made. A
/// directory that cannot be created is a UserError (E-io).
std::filesystem::path cachedBuild(const std::filesystem::path& root, std::string_view key,
                                  const std::string& product,
                                  const std::function<void(const BuildSite&)>& build);

/// Where build products shared by every design go (Verilator's runtime):
/// $SHIFTLAW_CACHE_DIR, else $XDG_CACHE_HOME/shiftlaw, else $HOME/.cache/shiftlaw, else the
/// temporary directory's shiftlaw-cache.
std::filesystem::path sharedCacheRoot();

} // namespace shiftlaw
