// pipeline: fully pipelined schedule at II = 1.
//
// Requires: widths inferred. Guarantees: the numbers do not change (a register delays, it does
// not compute); every path from an input to an output crosses the same number of registers.
//
// Each op gets a level: the clock edge after which its value is valid. Inputs are registered
// on entry (level 1). Ops that cost logic (mul, add, sub, neg, sat, trunc with an offset) are
// registered: level >= 1 + the latest operand level; a multiply split into port-sized partial
// products (split-wide-products, which runs first) costs two levels, its partial products and
// then their sum, so the sum is not chained into the adder that reads it. Wiring ops (shift,
// plain trunc) cost none; constants have no level. The latency is the ASAP one; within it the
// levels are those of schedulePipeline (pipeline_schedule.cpp), which needs the fewest delay
// bits. Operands arriving early are delayed through register chains shared by all readers, and
// outputs are all delayed to the latency.
#include "compiler/passes/passes.h"
#include "compiler/passes/pipeline_schedule.h"
#include "compiler/passes/rewrite.h"

#include <functional>
#include <map>

namespace shiftlaw::passes {

using namespace ir;

Module pipeline(const Module& m, PipelineInfo& info) {
  Module out = emptyLike(m);
  out.stage.pipelined = true;
  Builder b(out);
  std::vector<ValueId> map(m.size());
  std::vector<int> level; // indexed by new value
  std::map<std::pair<uint32_t, int>, ValueId> delayed;
  std::map<uint32_t, ValueId> chainRoot; // a delay register -> the value its chain delays
  auto levelOf = [&](ValueId v) { return level[v.index]; };
  auto setLevel = [&](ValueId v, int l) {
    if (level.size() <= v.index) level.resize(v.index + 1, -1);
    level[v.index] = l;
  };
  // The value v, valid at edge `at` (v's own level <= at), through shared register chains; a
  // shift as its delayed operand, shifted (the same bits: the operand's chain is shared).
  std::function<ValueId(ValueId, int)> delay = [&](ValueId v, int at) -> ValueId {
    if (auto root = chainRoot.find(v.index); root != chainRoot.end()) v = root->second;
    int l = levelOf(v);
    if (l < 0 || l >= at) return v;
    if (Op shift = out.ops[v.index]; shift.kind == OpKind::Shift && levelOf(shift.a) >= 0) {
      shift.a = delay(shift.a, at);
      ValueId s = b.create(shift);
      setLevel(s, at);
      return s;
    }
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
      chainRoot[r.index] = v;
      prev = r;
    }
    return prev;
  };
  PipelineSchedule schedule = schedulePipeline(m);
  std::vector<std::pair<int, ValueId>> outputs;
  for (uint32_t i = 0; i < m.size(); ++i) {
    Op op = m.ops[i];
    if (op.a.valid()) op.a = map[op.a.index];
    if (op.b.valid()) op.b = map[op.b.index];
    if (op.kind == OpKind::Output) {
      outputs.push_back({static_cast<int>(op.imm0), op.a});
      continue;
    }
    int l = schedule.level[i];
    if (op.kind != OpKind::Approx) {
      // An approx is a label on its implementation, valid when that is (the schedule keeps
      // them together); its argument is read by the error analysis only, never delayed.
      int operandsAt = l - pipelineCost(m, m.ops[i]);
      if (op.a.valid()) op.a = delay(op.a, operandsAt);
      if (op.b.valid()) op.b = delay(op.b, operandsAt);
    }
    ValueId v = b.create(op);
    setLevel(v, l);
    map[i] = v;
  }
  info.latency = schedule.latency;
  info.delayBits = schedule.delayBits;
  info.asapDelayBits = schedule.asapDelayBits;
  for (auto& [port, v] : outputs)
    b.output(port, delay(v, info.latency));
  // A shift whose readers all took it delayed (re-shifted from its operand's chain) is dead.
  return dce(out);
}

} // namespace shiftlaw::passes
