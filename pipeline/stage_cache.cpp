// The stage cache of `shiftlaw run` (pipeline/stage_cache.h).
#include "pipeline/stage_cache.h"

#include "support/atomic_file.h"
#include "support/cancellation.h"
#include "support/diagnostics.h"
#include "support/json_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <string_view>

#include <elf.h>
#include <filesystem>
#include <link.h>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "shiftlaw-stage-manifest";

[[noreturn]] void cacheError(const std::string& message) {
  userError(nullptr, {}, "E-run-cache", message);
}

std::string recovery(const std::string& stage) {
  return fmt::format("rerun with --force {} to redo the stage (or remove the directory)", stage);
}

Json toJson(const Manifest& m) {
  Json j;
  j["format"] = kFormat;
  j["stage"] = m.key.stage;
  j["version"] = m.version;
  j["options"] = m.key.options;
  j["inputs"] = Json(m.key.inputs);
  j["outputs"] = Json(m.outputs);
  j["digest"] = m.digest();
  j["seconds"] = m.seconds;
  j["facts"] = m.facts;
  return j;
}

/// JSON text with every object's keys sorted: what two manifests compare by, whatever order
/// their fields were written or read in.
std::string canonical(const Json& j) {
  return nlohmann::json::parse(j.dump()).dump();
}

/// The manifest's own hash: of its canonical text without the "self" field.
std::string selfHash(const Json& withoutSelf) {
  return contentHashHex(canonical(withoutSelf));
}

std::map<std::string, std::string> stringMap(const Json& j, const std::string& field,
                                             const std::string& path) {
  if (!j.contains(field) || !j[field].is_object())
    cacheError(fmt::format("{}: field '{}' is missing or not an object", path, field));
  std::map<std::string, std::string> m;
  for (const auto& [k, v] : j[field].items()) {
    if (!v.is_string())
      cacheError(fmt::format("{}: '{}' entry '{}' is not a string", path, field, k));
    m[k] = v.get<std::string>();
  }
  return m;
}

std::string stringField(const Json& j, const std::string& field, const std::string& path) {
  if (!j.contains(field) || !j[field].is_string())
    cacheError(fmt::format("{}: field '{}' is missing or not a string", path, field));
  return j[field].get<std::string>();
}

} // namespace

/// The running program's GNU build ID (the linker's hash of its output), as hex; "" without.
std::string gnuBuildId() {
  std::string id;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_NOTE) continue;
          const char* p = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
          const char* end = p + ph.p_memsz;
          while (p + sizeof(ElfW(Nhdr)) <= end) {
            const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
            const char* desc = p + sizeof(ElfW(Nhdr)) + ((note->n_namesz + 3) & ~3u);
            if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 &&
                std::string_view(p + sizeof(ElfW(Nhdr)), 3) == "GNU") {
              auto& hex = *static_cast<std::string*>(out);
              for (unsigned k = 0; k < note->n_descsz; ++k)
                hex += fmt::format("{:02x}", static_cast<unsigned char>(desc[k]));
              return 1;
            }
            p = desc + ((note->n_descsz + 3) & ~3u);
          }
        }
        return 1; // the first object is the program itself
      },
      &id);
  return id;
}

const std::string& buildIdentity() {
  static const std::string identity = [] {
    std::string id = gnuBuildId();
    if (id.empty()) {
      // A linker without build IDs: the executable's content, read once.
      try {
        id = contentHashHex(readFile(std::string("/proc/self/exe")));
      } catch (const UserError&) {
        // No procfs either: the version alone (a rebuild then needs --force all).
      }
    }
    return std::string(SHIFTLAW_VERSION) + "+" + id;
  }();
  return identity;
}

std::string Manifest::digest() const {
  std::string all;
  for (const auto& [path, hash] : outputs)
    all += path + '\0' + hash + '\n';
  return contentHashHex(all);
}

std::vector<std::string> listOutputs(const std::string& dirName) {
  std::vector<std::string> files;
  fs::path dir(dirName);
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    std::string name = it->path().filename().string();
    if (it->is_directory() && name.starts_with(".")) {
      it.disable_recursion_pending(); // a tool's build cache (.cosim, .verify, .synth)
      continue;
    }
    if (it->is_regular_file() && name != "manifest.json")
      files.push_back(fs::relative(it->path(), dir).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

StageCache::StageCache(std::string runDir) : runDir_(std::move(runDir)) {}

std::string StageCache::stageDir(const std::string& stage) const {
  return (fs::path(runDir_) / stage).string();
}

void StageCache::clearLeftovers() const {
  std::error_code ec;
  fs::remove_all(fs::path(runDir_) / ".work", ec);
}

std::optional<Manifest> StageCache::load(const std::string& stage) const {
  fs::path dir = stageDir(stage);
  std::error_code ec;
  if (!fs::exists(dir, ec)) return std::nullopt;
  if (!fs::is_directory(dir, ec))
    cacheError(fmt::format("'{}' is a file where the {} stage's directory belongs; {}",
                           dir.string(), stage, recovery(stage)));
  fs::path path = dir / "manifest.json";
  if (!fs::exists(path, ec))
    cacheError(fmt::format("'{}' has no manifest.json, so shiftlaw run did not write it (or it "
                           "was changed by hand); {}",
                           dir.string(), recovery(stage)));
  SourceFile file = SourceFile::load(path.string());
  Json j;
  try {
    j = Json(parseJsonFile(file));
  } catch (const UserError& e) {
    throw UserError(e.code(), std::string(e.what()) + "\nnote: the stage manifest is damaged; " +
                                  recovery(stage));
  }
  std::string where = path.string();
  if (!j.is_object() || j.value("format", "") != kFormat)
    cacheError(fmt::format("{}: not a shiftlaw stage manifest; {}", where, recovery(stage)));
  if (!j.contains("self") || !j["self"].is_string())
    cacheError(fmt::format("{}: field 'self' is missing; {}", where, recovery(stage)));
  std::string self = j["self"].get<std::string>();
  Json rest = j;
  rest.erase("self");
  if (selfHash(rest) != self)
    cacheError(fmt::format("{}: the manifest was edited by hand (its hash no longer matches its "
                           "content), so the stage's results cannot be trusted; {}",
                           where, recovery(stage)));
  Manifest m;
  m.key.stage = stringField(j, "stage", where);
  if (m.key.stage != stage)
    cacheError(fmt::format("{}: a manifest of stage '{}' in the {} stage's directory; {}", where,
                           m.key.stage, stage, recovery(stage)));
  m.version = stringField(j, "version", where);
  m.key.options = j.value("options", Json::object());
  m.key.inputs = stringMap(j, "inputs", where);
  m.outputs = stringMap(j, "outputs", where);
  m.seconds = j.value("seconds", 0.0);
  m.facts = j.value("facts", Json::object());
  for (const auto& [rel, hash] : m.outputs) {
    fs::path f = dir / rel;
    if (!fs::is_regular_file(f, ec))
      cacheError(fmt::format("'{}' is missing: the {} stage's directory was changed after the "
                             "stage wrote it; {}",
                             f.string(), stage, recovery(stage)));
    if (contentHashHex(readFile(f)) != hash)
      cacheError(fmt::format("'{}' changed after the {} stage wrote it (its content hash no "
                             "longer matches the manifest); {}",
                             f.string(), stage, recovery(stage)));
  }
  return m;
}

std::optional<Manifest> StageCache::reusable(const StageKey& key) const {
  std::optional<Manifest> m = load(key.stage);
  if (!m || m->version != buildIdentity() || canonical(m->key.options) != canonical(key.options) ||
      m->key.inputs != key.inputs)
    return std::nullopt;
  return m;
}

Manifest StageCache::run(const StageKey& key,
                         const std::function<Json(const std::string&)>& body) const {
  fs::path work = fs::path(runDir_) / ".work" / key.stage;
  fs::remove_all(work);
  fs::create_directories(work);
  auto start = std::chrono::steady_clock::now();
  Manifest m;
  m.key = key;
  m.version = buildIdentity();
  m.facts = body(work.string());
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const std::string& rel : listOutputs(work.string()))
    m.outputs[rel] = contentHashHex(readFile(work / rel));
  Json j = toJson(m);
  j["self"] = selfHash(j);
  writeFileAtomic((work / "manifest.json").string(), j.dump(2) + "\n");
  // The swap: a signal waits until the new directory is in place.
  fs::path final = stageDir(key.stage), old = fs::path(runDir_) / ".work" / (key.stage + ".old");
  CriticalSection critical;
  fs::remove_all(old);
  if (fs::exists(final)) fs::rename(final, old);
  fs::rename(work, final);
  fs::remove_all(old);
  return m;
}

std::optional<double> recordedSeconds(const std::string& runDir, const std::string& stage) {
  fs::path m = fs::path(runDir) / stage / "manifest.json";
  if (!fs::exists(m)) return std::nullopt;
  return Json::parse(readFile(m)).value("seconds", 0.0);
}

} // namespace shiftlaw::pipeline
