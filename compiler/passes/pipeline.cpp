// pipeline: fully pipelined schedule at II = 1.
//
// Requires: widths inferred. Guarantees: the numbers do not change (a register delays, it does
// not compute); every path from an input to an output crosses the same number of registers.
//
// Each op gets a level: the clock edge after which its value is valid. Inputs are registered
// on entry (level 1). Ops that cost logic (mul, add, sub, neg, sat, trunc with an offset) are
// registered: level = 1 + the latest operand level, and earlier operands are delayed through
// reg chains (shared by all consumers). A multiply split into port-sized partial products
// (split-wide-products, which runs first) costs two levels: its partial products, then their
// sum, so the sum is not chained into the adder that reads it. Wiring ops (shift, plain trunc) take
// their operand's level; constants have none; an approx takes its implementation's. Outputs are all
// delayed to the latest output level: the latency.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

#include <map>

namespace shiftlaw::passes {

using namespace ir;

Module pipeline(const Module& m, PipelineInfo& info) {
  Module out;
  out.top = m.top;
  out.inputs = m.inputs;
  out.outputs = m.outputs;
  out.tables = m.tables;
  out.stage = m.stage;
  out.stage.pipelined = true;
  Builder b(out);
  std::vector<ValueId> map(m.size());
  std::vector<int> level; // indexed by new value
  std::map<std::pair<uint32_t, int>, ValueId> delayed;
  auto levelOf = [&](ValueId v) { return level[v.index]; };
  auto setLevel = [&](ValueId v, int l) {
    if (level.size() <= v.index) level.resize(v.index + 1, -1);
    level[v.index] = l;
  };
  // The value v, valid at edge `at` (v's own level <= at), through shared register chains.
  auto delay = [&](ValueId v, int at) {
    int l = levelOf(v);
    if (l < 0 || l >= at) return v;
    auto it = delayed.find({v.index, at});
    if (it != delayed.end()) return it->second;
    ValueId prev = v;
    for (int k = l + 1; k <= at; ++k) {
      auto step = delayed.find({v.index, k});
      if (step != delayed.end()) {
        prev = step->second;
        continue;
      }
      const std::string& base = out.ops[v.index].name;
      ValueId r = b.reg(prev, base.empty() ? "" : base + "_d" + std::to_string(k - l));
      setLevel(r, k);
      delayed[{v.index, k}] = r;
      prev = r;
    }
    return prev;
  };
  std::vector<std::pair<int, ValueId>> outputs;
  for (uint32_t i = 0; i < m.size(); ++i) {
    Op op = m.ops[i];
    if (op.a.valid()) op.a = map[op.a.index];
    if (op.b.valid()) op.b = map[op.b.index];
    if (op.kind == OpKind::Output) {
      outputs.push_back({static_cast<int>(op.imm0), op.a});
      continue;
    }
    if (op.kind == OpKind::Approx) {
      // A label on its implementation: valid when that is; its argument is read by the
      // error analysis only, so it is never delayed to meet it.
      ValueId v = b.create(op);
      setLevel(v, levelOf(op.b));
      map[i] = v;
      continue;
    }
    int operandLevel = 0;
    for (ValueId v : {op.a, op.b})
      if (v.valid()) operandLevel = std::max(operandLevel, levelOf(v));
    int cost = !producesRegister(op) ? 0 : op.kind == OpKind::Mul && op.binding.portA > 0 ? 2 : 1;
    int l;
    if (op.kind == OpKind::Const)
      l = -1;
    else if (op.kind == OpKind::Input)
      l = 1;
    else
      l = operandLevel + cost;
    int operandsAt = l - cost;
    if (op.a.valid()) op.a = delay(op.a, operandsAt);
    if (op.b.valid()) op.b = delay(op.b, operandsAt);
    ValueId v = b.create(op);
    setLevel(v, l);
    map[i] = v;
  }
  info.latency = 1;
  for (auto& [port, v] : outputs)
    info.latency = std::max(info.latency, levelOf(v));
  for (auto& [port, v] : outputs)
    b.output(port, delay(v, info.latency));
  return out;
}

} // namespace shiftlaw::passes
