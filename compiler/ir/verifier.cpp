// The IR verifier, run after every pass (always: it is linear and cheap).
//
// Checked invariants:
//   1. Every operand refers to an earlier op (SSA, topological order) that defines a value.
//   2. Each op has exactly the operands its row in ops.def declares; unused operand slots are
//   empty.
//   3. Each result frac follows the frac rule of resultFrac(); Input types equal the port formats.
//   4. Inputs: one Input op per input port. Outputs: one Output op per output port.
//   5. Trunc offsets are >= 0; Sat bounds are ordered; Shift amounts are within +-128.
//   6. After lower-const-mul: no CMul. After infer-widths: every width is in [1, 64].
//   7. Before pipeline: no Reg. A reg's cycles (imm0) are 0 (one register) or in [2, 256].
//   7a. Lookups read existing tables, with an index no finer than the table's index frac;
//   every table has 2^addrBits entries (addrBits 1..16); lowbits keeps 1..62 bits of an
//   operand no finer than its frac; approx names a known function and a bound >= 0.
//   8. Bindings only on muls, only in a dsp-shared (step, dsp) or products-split (split)
//      module. Dsp-shared: not pipelined; every mul has a step >= 1 and a unit >= 0, no two
//      share a (step, unit), and a mul's operands depend only on muls of earlier steps.
//      Products-split: both ports in [2, 64].
//   9. Flags (OpFlags) only on their ops, each where its pass's condition holds:
//      fused-csign on an add or sub of two distinct operands whose fused operand
//      (fusedCSignOperand) is a csign; in-adders on a csign whose every reader is a
//      fused-csign add/sub steering it, or a constant whose every reader is an in-adders csign
//      reading it as the magnitude, not the select; early-compares on a sat of a pipelined
//      module whose bounds move through its offset trunc (earlyCompareBounds), split-compares
//      only with it and an operand of at least 2 bits; saturated-on-load on an input of a
//      pipelined module read by exactly one op, a sat; b-first on a multiply, neither split
//      nor dsp-shared, whose b is a sum (isSum) and a is not.
// Unchecked (guaranteed by construction, proven by tests): that widths are large enough for
// every input in range (infer-widths derives them from a sound interval analysis).
#include "compiler/ir/ir.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <set>

namespace shiftlaw::ir {

namespace {

/// Invariant 8 for op i. `lastStep` holds, per value, the latest mul step it depends on.
template <typename Broken> void verifyBinding(const Module& m, uint32_t i, Broken& broken) {
  const Op& op = m.ops[i];
  const MulBinding& b = op.binding;
  bool scheduled = b.step != 0 || b.unit != -1, split = b.portA != 0 || b.portB != 0;
  if ((scheduled || split) && op.kind != OpKind::Mul) broken(i, "a binding on a non-multiply");
  if (scheduled && !m.stage.dspShared) broken(i, "a DSP step outside a dsp-shared module");
  if (split && !m.stage.productsSplit) broken(i, "a split outside a products-split module");
  if (split && (b.portA < 2 || b.portA > 64 || b.portB < 2 || b.portB > 64))
    broken(i, "split ports outside [2, 64]");
  if (m.stage.dspShared && op.kind == OpKind::Mul && (b.step < 1 || b.unit < 0))
    broken(i, "a multiply without a DSP step in a dsp-shared module");
}

/// Invariant 8's schedule: a mul's operands are ready before its step, no DSP used twice in
/// one step.
template <typename Broken> void verifySchedule(const Module& m, Broken& broken) {
  if (!m.stage.dspShared) return;
  if (m.stage.pipelined) broken(0, "a module both pipelined and dsp-shared");
  std::vector<int> ready(m.size(), 0);
  std::set<std::pair<int, int>> taken;
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    int operands = 0;
    for (ValueId v : {op.a, op.b})
      if (v.valid()) operands = std::max(operands, ready[v.index]);
    if (op.kind != OpKind::Mul) {
      ready[i] = operands;
      continue;
    }
    if (operands >= op.binding.step)
      broken(i, fmt::format("step {} reads a product of step {}", op.binding.step, operands));
    if (!taken.insert({op.binding.step, op.binding.unit}).second)
      broken(i, fmt::format("dsp {} used twice in step {}", op.binding.unit, op.binding.step));
    ready[i] = op.binding.step;
  }
}

/// Invariant 9: each flag on its own kind of op, where the pass that sets it may.
template <typename Broken> void verifyFlags(const Module& m, Broken& broken) {
  std::vector<std::vector<uint32_t>> readers(m.size());
  for (uint32_t i = 0; i < m.size(); ++i)
    for (ValueId v : {m.ops[i].a, m.ops[i].b})
      if (v.valid() && v.index < m.size() &&
          (readers[v.index].empty() || readers[v.index].back() != i))
        readers[v.index].push_back(i);
  auto steers = [&](uint32_t r, uint32_t v) { // reader r takes csign v into its adder
    const Op& o = m.ops[r];
    return o.flags.fusedCSign && fusedCSignOperand(m, o).index == v;
  };
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    const OpFlags& f = op.flags;
    if (!f.any()) continue;
    auto only = [&](bool set, bool allowed, const char* what) {
      if (set && !allowed) broken(i, fmt::format("{} on a '{}'", what, opInfo(op.kind).mnemonic));
    };
    only(f.fusedCSign, op.kind == OpKind::Add || op.kind == OpKind::Sub, "fused-csign");
    only(f.inAdders, op.kind == OpKind::CSign || op.kind == OpKind::Const, "in-adders");
    only(f.earlyCompares || f.splitCompares, op.kind == OpKind::Sat, "early-compares");
    only(f.saturatedOnLoad, op.kind == OpKind::Input, "saturated-on-load");
    only(f.bFirst, op.kind == OpKind::Mul, "b-first");
    if (f.fusedCSign && (op.a == op.b || m.op(fusedCSignOperand(m, op)).kind != OpKind::CSign))
      broken(i, "fused-csign without a csign operand of its own to steer");
    if (f.inAdders && op.kind == OpKind::CSign)
      for (uint32_t r : readers[i])
        if (!steers(r, i)) broken(i, fmt::format("in-adders, but %{} does not steer it", r));
    if (f.inAdders && op.kind == OpKind::Const)
      for (uint32_t r : readers[i]) {
        const Op& c = m.ops[r];
        if (c.kind != OpKind::CSign || !c.flags.inAdders || c.a.index != i || c.b.index == i)
          broken(i, fmt::format("in-adders, but %{} is no in-adders csign of its magnitude", r));
      }
    if (f.earlyCompares && (!m.stage.pipelined || !earlyCompareBounds(m, op)))
      broken(i, "early-compares without a pipelined offset rounding to compare before");
    if (f.splitCompares && (!f.earlyCompares || signalWidth(m, m.op(op.a).a) < 2))
      broken(i, "split-compares without early compares of at least 2 bits");
    if (f.saturatedOnLoad &&
        (!m.stage.pipelined || readers[i].size() != 1 || m.ops[readers[i][0]].kind != OpKind::Sat))
      broken(i, "saturated-on-load, but not read by exactly one sat of a pipelined module");
    if (f.bFirst &&
        (op.binding.portA != 0 || m.stage.dspShared || !isSum(m, op.b) || isSum(m, op.a)))
      broken(i, "b-first on a multiply whose b is not its one sum operand");
  }
}

} // namespace

void verify(const Module& m, const std::string& afterPass) {
  auto broken = [&](uint32_t i, const std::string& what) {
    throw InternalError(fmt::format("IR verifier failed after pass '{}' at %{}: {}\n{}", afterPass,
                                    i, what, print(m)));
  };
  std::vector<int> inputSeen(m.inputs.size(), 0), outputSeen(m.outputs.size(), 0);
  for (uint32_t i = 0; i < m.ops.size(); ++i) {
    const Op& op = m.ops[i];
    const OpInfo& info = opInfo(op.kind);
    ValueId operands[2] = {op.a, op.b};
    for (int k = 0; k < 2; ++k) {
      bool wanted = k < info.numOperands;
      if (wanted != operands[k].valid())
        broken(i, fmt::format("'{}' takes {} operand(s)", info.mnemonic, info.numOperands));
      if (!wanted) continue;
      if (operands[k].index >= i) broken(i, "operand does not precede its use");
      if (m.ops[operands[k].index].kind == OpKind::Output) broken(i, "operand is an output");
    }
    if (op.kind != OpKind::Output && op.type.frac != resultFrac(m, op))
      broken(i, fmt::format("frac {} breaks the frac rule (expected {})", op.type.frac,
                            resultFrac(m, op)));
    switch (op.kind) {
    case OpKind::Input: {
      if (op.imm0 < 0 || static_cast<size_t>(op.imm0) >= m.inputs.size()) broken(i, "bad port");
      ++inputSeen[static_cast<size_t>(op.imm0)];
      const FixFormat& f = m.inputs[static_cast<size_t>(op.imm0)].format;
      if (op.type.frac != f.frac || (op.type.width && op.type.width != f.width))
        broken(i, "input type differs from its port format");
      break;
    }
    case OpKind::Output:
      if (op.imm0 < 0 || static_cast<size_t>(op.imm0) >= m.outputs.size()) broken(i, "bad port");
      ++outputSeen[static_cast<size_t>(op.imm0)];
      break;
    case OpKind::CMul:
      if (m.stage.constMulsLowered) broken(i, "cmul after lower-const-mul");
      if (op.imm0 == 0) broken(i, "cmul by zero");
      break;
    case OpKind::Trunc:
      if (op.imm1 < 0) broken(i, "negative rounding offset");
      break;
    case OpKind::Sat:
      if (op.imm0 > op.imm1) broken(i, "saturation bounds out of order");
      break;
    case OpKind::Shift:
      if (op.imm0 == 0 || op.imm0 < -128 || op.imm0 > 128) broken(i, "shift amount out of range");
      break;
    case OpKind::Reg:
      if (!m.stage.pipelined) broken(i, "register before the pipeline pass");
      if (op.imm0 == 1 || op.imm0 < 0 || op.imm0 > kMaxDelayLineCycles)
        broken(i, "a delay line's cycles outside [2, 256]");
      break;
    case OpKind::Lookup:
      if (op.imm0 < 0 || static_cast<size_t>(op.imm0) >= m.tables.size())
        broken(i, "lookup of a table that does not exist");
      else if (m.op(op.a).type.frac > m.tables[static_cast<size_t>(op.imm0)].indexFrac)
        broken(i, "lookup index finer than its table's index frac");
      break;
    case OpKind::LowBits:
      if (op.imm0 < 1 || op.imm0 > 62) broken(i, "lowbits count outside [1, 62]");
      if (m.op(op.a).type.frac > op.imm1) broken(i, "lowbits operand finer than its frac");
      break;
    case OpKind::Approx:
      if (op.imm0 < 0 || op.imm0 >= kNumMathFunctions) broken(i, "approx of an unknown function");
      if (op.imm1 < 0) broken(i, "negative approx bound");
      break;
    default:
      break;
    }
    verifyBinding(m, i, broken);
    if (m.stage.widthsInferred && op.kind != OpKind::Output &&
        (op.type.width < 1 || op.type.width > 64))
      broken(i, fmt::format("width {} outside [1, 64]", op.type.width));
  }
  verifySchedule(m, broken);
  verifyFlags(m, broken);
  for (size_t t = 0; t < m.tables.size(); ++t)
    if (m.tables[t].addrBits < 1 || m.tables[t].addrBits > 16 ||
        m.tables[t].values.size() != (size_t(1) << m.tables[t].addrBits))
      broken(0, fmt::format("table t{} does not have 2^addrBits entries", t));
  for (size_t p = 0; p < inputSeen.size(); ++p)
    if (inputSeen[p] > 1) broken(0, fmt::format("input port {} defined {} times", p, inputSeen[p]));
  for (size_t p = 0; p < outputSeen.size(); ++p)
    if (outputSeen[p] != 1)
      broken(0, fmt::format("output port {} driven {} times", p, outputSeen[p]));
}

} // namespace shiftlaw::ir
