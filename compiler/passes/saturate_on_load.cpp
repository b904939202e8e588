// saturate-on-load: an input read only by its saturation has no register of its own; the sat
// is its register, loading the port saturated.
//
// Requires: pipelined (pipeline registers every input on entry and puts its saturation at the
// same edge: ir::producesRegister). Guarantees: the numbers and the timing do not change (one
// register either way, at the same edge, as wide: the sat keeps its port's width); the
// compares sit in front of the register as logic on the port's bits (on iCE40 they drive the
// flip-flops' set/reset), where the port's own register would be, instead of a carry chain
// behind it.
//
// Transformations:
//   x = input "p" read by one sat s only  ->  x {saturated-on-load} (no register), s registers
//   an input with any other reader keeps its register; its sat stays logic behind it
#include "compiler/passes/passes.h"

namespace shiftlaw::passes {

using namespace ir;

Module saturateOnLoad(const Module& m) {
  if (!m.stage.pipelined) return m; // a dsp-shared module registers its inputs on acceptance
  // Per input: its one reader if that is a sat; -1 none yet, -2 another reader (or a second).
  std::vector<int64_t> reader(m.size(), -1);
  for (uint32_t r = 0; r < m.size(); ++r)
    for (ValueId v : {m.ops[r].a, m.ops[r].b}) {
      if (!v.valid() || m.op(v).kind != OpKind::Input || reader[v.index] == r) continue;
      bool first = reader[v.index] == -1 && m.ops[r].kind == OpKind::Sat;
      reader[v.index] = first ? static_cast<int64_t>(r) : -2;
    }
  Module out = m;
  for (uint32_t i = 0; i < m.size(); ++i)
    if (m.ops[i].kind == OpKind::Input && reader[i] >= 0) out.ops[i].flags.saturatedOnLoad = true;
  return out;
}

} // namespace shiftlaw::passes
