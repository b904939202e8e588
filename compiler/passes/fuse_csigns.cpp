// fuse-csigns: an add or sub of a csign steers the csign into its own adder.
//
// Requires: nothing (the final module: what each adder reads directly, after the schedule's
// registers). Guarantees: the numbers and the timing do not change. x + csign(t, s) adds t, or
// -t = ~t + 1 where s < 0, so it is one carry chain whose t bits are XORed with s's sign bit,
// which is also the carry in (on iCE40 two logic cells a bit, against four for a negation, a
// mux and an adder); x - csign(t, s) the other way round. A csign that every reader fuses has
// no signal of its own, nor a constant that only such csigns read (a CORDIC's angle steps
// z - csign(c, z) are a choice of two constants in the adder).
//
// Transformations, in order:
//   1. x - csign(t, s), x + csign(t, s), csign(t, s) + x  (x not that csign)  -> {fused-csign}
//      (an add of two csigns fuses its b; the other keeps its signal)
//   2. csign whose every reader fused it in step 1                           -> {in-adders}
//   3. const whose every reader is a step-2 csign reading it as the magnitude -> {in-adders}
#include "compiler/passes/passes.h"

namespace shiftlaw::passes {

using namespace ir;

namespace {

/// Whether add/sub `op` can take one of its operands, a csign, into its adder.
bool canFuse(const Module& m, const Op& op) {
  if ((op.kind != OpKind::Add && op.kind != OpKind::Sub) || op.a == op.b) return false;
  return m.op(fusedCSignOperand(m, op)).kind == OpKind::CSign;
}

} // namespace

Module fuseCSigns(const Module& m) {
  Module out = m;
  std::vector<Op>& ops = out.ops;
  for (Op& op : ops)
    op.flags.fusedCSign = canFuse(m, op);
  // A value keeps its signal while one reader needs it; readers follow what they read.
  std::vector<bool> signal(m.size(), false);
  for (uint32_t r = 0; r < m.size(); ++r) {
    const Op& op = ops[r];
    for (ValueId v : {op.a, op.b}) {
      if (!v.valid()) continue;
      bool steered = op.flags.fusedCSign && fusedCSignOperand(out, op) == v;
      bool constantOfACSign = op.kind == OpKind::CSign && op.a == v && op.b != v &&
                              m.op(v).kind == OpKind::Const; // decided with its csign, below
      if (!steered && !constantOfACSign) signal[v.index] = true;
    }
  }
  for (uint32_t i = 0; i < m.size(); ++i)
    if (ops[i].kind == OpKind::CSign) ops[i].flags.inAdders = !signal[i];
  // A constant's csigns are decided above, so a csign that keeps its signal names it too.
  for (uint32_t r = 0; r < m.size(); ++r)
    if (ops[r].kind == OpKind::CSign && !ops[r].flags.inAdders) signal[ops[r].a.index] = true;
  for (uint32_t i = 0; i < m.size(); ++i)
    if (ops[i].kind == OpKind::Const) ops[i].flags.inAdders = !signal[i];
  return out;
}

} // namespace shiftlaw::passes
