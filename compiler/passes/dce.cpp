// dce: removes every op that no output depends on. Input ops stay (they are ports).
// Guarantees: outputs unchanged; ops keep their relative order.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

namespace shiftlaw::passes {

using namespace ir;

Module dce(const Module& m) {
  std::vector<bool> live(m.size(), false);
  for (uint32_t i = m.size(); i-- > 0;) {
    const Op& op = m.ops[i];
    if (op.kind == OpKind::Output || op.kind == OpKind::Input) live[i] = true;
    if (!live[i]) continue;
    if (op.a.valid()) live[op.a.index] = true;
    if (op.b.valid()) live[op.b.index] = true;
  }
  uint32_t index = 0;
  return rebuild(m, [&](Builder& b, const Op& op) -> ValueId {
    bool isLive = live[index++];
    return isLive ? keep(b, op) : ValueId{};
  });
}

} // namespace shiftlaw::passes
