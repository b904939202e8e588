// split-wide-products: binds each multiply wider than the target's DSP ports to those ports.
//
// Requires: widths inferred, not scheduled yet: pipeline then gives a split multiply two levels
// (its partial products, their sum); never before schedule-dsp, whose multipliers are muxed.
// Guarantees: a mul whose operands (at the widths the Verilog declares them: a product's is
// wa + wb) need more than one portA x portB DSP carries split portA x portB; every other op is
// unchanged, and the module is marked products-split. The numbers do not change: the backend
// writes the product as its exact sum of port-sized partial products (mul_split.h).
//
// It runs when narrowing the operands to the ports (narrow-mul-operands) would miss the error
// target: exact products at the price of more DSPs.
#include "compiler/passes/passes.h"
#include "compiler/targets/mul_split.h"

namespace shiftlaw::passes {

using namespace ir;

namespace {

/// The width the Verilog declares a value at: its type's, a product's wa + wb.
int declaredWidth(const Module& m, ValueId v) {
  const Op& o = m.op(v);
  return o.kind == OpKind::Mul ? m.op(o.a).type.width + m.op(o.b).type.width : o.type.width;
}

} // namespace

Module splitWideProducts(const Module& m, int portA, int portB) {
  SHIFTLAW_ASSERT(m.stage.widthsInferred && !m.stage.dspShared,
                  "split-wide-products needs inferred widths and no DSP sharing");
  Module out = m;
  out.stage.productsSplit = true;
  for (uint32_t i = 0; i < out.size(); ++i) {
    Op& op = out.ops[i];
    if (op.kind != OpKind::Mul) continue;
    MulSplit split = planMulSplit(declaredWidth(m, op.a), declaredWidth(m, op.b), portA, portB);
    if (split.products() > 1) op.binding.portA = portA, op.binding.portB = portB;
  }
  return out;
}

int dspMultipliesOf(const Module& m, uint32_t mulIndex) {
  const Op& o = m.ops[mulIndex];
  if (o.binding.portA == 0) return 1;
  return planMulSplit(declaredWidth(m, o.a), declaredWidth(m, o.b), o.binding.portA,
                      o.binding.portB)
      .products();
}

} // namespace shiftlaw::passes
