// libFuzzer target: arbitrary bytes as a policy.json through Policy::parse, then the parsed
// policy acts once, as eval and rollout would. A UserError is the expected rejection;
// anything else (another exception, a sanitizer report, a hang) is a bug.
//
// Byte mutations mostly break the JSON, so half the mutations are structure-aware: a text
// that parses gets one value replaced (an edge-case number, a shorter or longer array, a
// dropped key, another type), which takes the search past the lexer into the field checks.
#include "trainer/rl/policy.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace shiftlaw;
using Json = nlohmann::json;

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

namespace {

void collect(Json& v, std::vector<Json*>& out) {
  out.push_back(&v);
  if (v.is_structured())
    for (Json& child : v)
      collect(child, out);
}

/// One structural change to `v`, chosen by `rng`.
void mutateValue(Json& v, std::mt19937& rng) {
  static const Json numbers[] = {0,     1,    2,     3,     4,        5,         8,
                                 9,     -1,   65536, 65537, 1L << 31, INT64_MIN, UINT64_MAX,
                                 1e300, 1e39, 3.5,   -0.0,  1e-320,   0.5};
  static const char* strings[] = {
      "shiftlaw-policy", "pendulum",    "mountaincar", "cartpole", "delfly",   "gaussian",
      "squashed",        "categorical", "tanh",        "relu",     "identity", ""};
  switch (rng() % 6) {
  case 0:
    v = numbers[rng() % std::size(numbers)];
    return;
  case 1:
    v = strings[rng() % std::size(strings)];
    return;
  case 2: // drop an element or a key
    if (v.is_array() && !v.empty()) v.erase(rng() % v.size());
    if (v.is_object() && !v.empty()) v.erase(std::next(v.begin(), rng() % v.size()).key());
    return;
  case 3: // grow an array by a copy of one of its elements
    if (v.is_array() && !v.empty()) v.push_back(Json(v[rng() % v.size()]));
    return;
  case 4: {
    static const Json others[] = {true, false, nullptr, Json::object(), Json::array()};
    v = others[rng() % std::size(others)];
    return;
  }
  default: // resize an array of numbers
    if (v.is_array()) {
      size_t n = rng() % 8;
      while (v.size() > n)
        v.erase(v.size() - 1);
      while (v.size() < n)
        v.push_back(0.25);
    }
  }
}

} // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize,
                                          unsigned seed) {
  std::mt19937 rng(seed);
  if (rng() % 2) return LLVMFuzzerMutate(data, size, maxSize);
  Json j = Json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return LLVMFuzzerMutate(data, size, maxSize);
  std::vector<Json*> nodes;
  collect(j, nodes);
  mutateValue(*nodes[rng() % nodes.size()], rng);
  std::string out = j.dump(rng() % 2 ? 1 : -1);
  if (out.size() > maxSize) return LLVMFuzzerMutate(data, size, maxSize);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 65536) return 0;
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    rl::Policy p = rl::Policy::parse(SourceFile("policy.json", text));
    std::vector<float> obs(static_cast<size_t>(p.obsSize), 0.5f), normalized(obs.size());
    p.normalizedObservation(obs.data(), normalized.data());
    double action[8] = {};
    p.plantAction(obs.data(), action);
  } catch (const UserError&) {
  }
  return 0;
}
