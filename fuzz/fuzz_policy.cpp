// libFuzzer target: arbitrary bytes as a policy.json through Policy::parse, then the parsed
// policy acts once, as eval and rollout would. A UserError is the expected rejection;
// anything else (another exception, a sanitizer report, a hang) is a bug.
#include "trainer/rl/policy.h"

#include <string>
#include <vector>

using namespace shiftlaw;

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
