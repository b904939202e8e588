// Which multiplies a "+"-only DSP pre-adder takes: the prediction that synth checks against
// yosys's packing (DSP48E1 cells with USE_DPORT = TRUE).
//
// yosys 0.23's xilinx_dsp packs (A + B) * C when the multiply's operand is a 2-input "$add"
// used by nothing else, optionally through one register (ADREG), and the sum fits the
// pre-adder's 25 bits (reference/fpga.md; a subtraction is not packed).
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

namespace shiftlaw::passes {

using namespace ir;

int countPreAdders(const Module& m, int preAdderWidth) {
  if (!m.stage.pipelined) return 0; // a shared DSP's operands come through muxes
  std::vector<uint32_t> uses = useCounts(m);
  auto packable = [&](ValueId v) {
    const Op& op = m.op(v);
    return op.kind == OpKind::Add && uses[v.index] == 1 && op.type.width <= preAdderWidth &&
           m.op(op.a).type.width <= preAdderWidth && m.op(op.b).type.width <= preAdderWidth;
  };
  int count = 0;
  for (const Op& op : m.ops) {
    if (op.kind != OpKind::Mul) continue;
    // One pre-adder per DSP: the first operand that qualifies takes it.
    for (ValueId v : {op.a, op.b}) {
      const Op& src = m.op(v);
      if (packable(v) || (src.kind == OpKind::Reg && uses[v.index] == 1 && packable(src.a))) {
        ++count;
        break;
      }
    }
  }
  return count;
}

} // namespace shiftlaw::passes
