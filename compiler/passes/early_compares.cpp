// early-compares: a saturation behind a registered rounding compares a stage early.
//
// Requires: pipelined. Guarantees: the numbers and the timing do not change. A sat reading an
// offset trunc (a register: the rounding's constant add) decides "above hi" and "below lo" on
// what the trunc's register loads, with the bounds moved through the rounding
// (ir::earlyCompareBounds), so both compares are flag registers beside the trunc's and the
// sat's own stage is a two-way mux of constants (on iCE40 the flip-flops' set/reset), not a
// carry chain in front of its register. A compare wider than `splitAbove` bits is split in
// halves: two carry chains of half the length side by side, joined by one LUT level in the
// sat's stage (shorter chains meet 48 MHz on iCE40 as they are).
//
// Transformations:
//   sat(trunc(x, offset c) dropping d bits, lo, hi)
//     -> {early-compares}: the flags x > (hi + 1) 2^d - c - 1 and x < lo 2^d - c a stage early
//     -> and {split-compares} when x's signal is wider than splitAbove bits
//   a sat of anything else (an input, a plain trunc, a sum) compares in its own stage
#include "compiler/passes/passes.h"

namespace shiftlaw::passes {

using namespace ir;

Module earlyCompares(const Module& m, int splitAbove) {
  if (!m.stage.pipelined) return m; // unregistered: no stage to move the compares into
  Module out = m;
  for (Op& op : out.ops) {
    if (op.kind != OpKind::Sat || !earlyCompareBounds(m, op)) continue;
    op.flags.earlyCompares = true;
    op.flags.splitCompares = signalWidth(m, m.op(op.a).a) > splitAbove;
  }
  return out;
}

} // namespace shiftlaw::passes
