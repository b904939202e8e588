// order-mul-operands: a multiply names its sum operand first.
//
// Requires: nothing (the final module: a sum through its pipeline register still counts).
// Guarantees: the numbers do not change (a product is commutative; the IR's operand order and
// so the C model's stay as they are). With operands of one width, yosys's xilinx_dsp keeps
// them in the order the Verilog writes them, and only the first (the DSP48's A port) reaches
// the pre-adder: a multiply whose b is a sum (a two-input add, or one through one register)
// and whose a is not is written b first, so the pre-adder gets the sum balance-sums ended in
// an add for it and countPreAdders predicts. Other mappers take either order, so the form is
// canonical for every target.
//
// Transformations:
//   mul a, b with isSum(b) and not isSum(a), one DSP's, not dsp-shared  ->  {b-first}
//   a dsp-shared multiply's operands come through the DSP's muxes: left alone
#include "compiler/passes/passes.h"

namespace shiftlaw::passes {

using namespace ir;

Module orderMulOperands(const Module& m) {
  if (m.stage.dspShared) return m;
  Module out = m;
  for (Op& op : out.ops)
    if (op.kind == OpKind::Mul && op.binding.portA == 0)
      op.flags.bFirst = isSum(m, op.b) && !isSum(m, op.a);
  return out;
}

} // namespace shiftlaw::passes
