// balance-sums: rebuilds every adder tree as a balanced tree of 2-input adds and subs.
//
// Requires: nothing. Guarantees: bit-exact (exact arithmetic is associative); each tree of n
// signed leaves costs n - 1 add/sub and has depth ceil(log2 n); a neg survives only when every
// leaf of its tree is negative. Two-input adds are what keeps yosys on carry chains instead of
// its multi-operand compressor trees (reference/fpga.md).
//
// Transformations:
//   root := add/sub/neg whose value is used by a non-sum op, an output, or more than once
//   leaves(root) := the signed non-sum operands reached through single-use add/sub/neg
//   pair (+a, +b) -> +add(a, b);  (+a, -b) -> +sub(a, b);  (-a, +b) -> +sub(b, a);
//   (-a, -b) -> -add(a, b);  repeated level by level, left to right.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

namespace shiftlaw::passes {

using namespace ir;

namespace {

bool isSum(OpKind k) { return k == OpKind::Add || k == OpKind::Sub || k == OpKind::Neg; }

struct Leaf {
  ValueId value; // in the old module
  bool negative;
};

} // namespace

Module balanceSums(const Module& m) {
  std::vector<uint32_t> uses = useCounts(m);
  std::vector<bool> root(m.size(), false);
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    if (isSum(op.kind) && uses[i] != 1) root[i] = true;
    for (ValueId v : {op.a, op.b})
      if (v.valid() && isSum(m.op(v).kind) && !isSum(op.kind)) root[v.index] = true;
  }
  // Interior sum nodes are rebuilt as part of their root; skip them on their own.
  std::vector<bool> interior(m.size(), false);
  for (uint32_t i = 0; i < m.size(); ++i)
    if (isSum(m.ops[i].kind) && !root[i]) interior[i] = true;

  auto collect = [&](uint32_t rootIndex) {
    std::vector<Leaf> leaves;
    std::vector<Leaf> stack{{ValueId{rootIndex}, false}};
    while (!stack.empty()) {
      Leaf l = stack.back();
      stack.pop_back();
      const Op& op = m.op(l.value);
      bool expand = isSum(op.kind) && (l.value.index == rootIndex || interior[l.value.index]);
      if (!expand) {
        leaves.push_back(l);
        continue;
      }
      // Push right before left so leaves come out in source order.
      if (op.kind == OpKind::Neg) stack.push_back({op.a, !l.negative});
      else {
        stack.push_back({op.b, op.kind == OpKind::Sub ? !l.negative : l.negative});
        stack.push_back({op.a, l.negative});
      }
    }
    return leaves;
  };

  std::vector<ValueId> map(m.size());
  Module out;
  out.top = m.top;
  out.inputs = m.inputs;
  out.outputs = m.outputs;
  out.stage = m.stage;
  Builder b(out);
  for (uint32_t i = 0; i < m.size(); ++i) {
    Op op = m.ops[i];
    if (interior[i]) continue;
    if (!root[i]) {
      if (op.a.valid()) op.a = map[op.a.index];
      if (op.b.valid()) op.b = map[op.b.index];
      map[i] = keep(b, op);
      continue;
    }
    std::vector<Leaf> leaves = collect(i);
    std::vector<std::pair<ValueId, bool>> level;
    for (const Leaf& l : leaves) level.push_back({map[l.value.index], l.negative});
    const std::string& name = op.name;
    while (level.size() > 1) {
      std::vector<std::pair<ValueId, bool>> nextLevel;
      for (size_t k = 0; k + 1 < level.size(); k += 2) {
        auto [x, nx] = level[k];
        auto [y, ny] = level[k + 1];
        if (nx == ny) nextLevel.push_back({b.add(x, y, name), nx});
        else if (!nx) nextLevel.push_back({b.sub(x, y, name), false});
        else nextLevel.push_back({b.sub(y, x, name), false});
      }
      if (level.size() % 2) nextLevel.push_back(level.back());
      level = std::move(nextLevel);
    }
    auto [v, negative] = level[0];
    map[i] = negative ? b.neg(v, name) : v;
  }
  return out;
}

} // namespace shiftlaw::passes
