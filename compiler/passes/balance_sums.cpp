// balance-sums: rebuilds every adder tree as a tree of 2-input adds and subs, shaped by when
// its leaves become available.
//
// Requires: nothing. Guarantees: bit-exact (exact arithmetic is associative); each tree of n
// signed leaves costs at most n - 1 add/sub; a neg survives only when every leaf of its tree is
// negative; constant leaves are merged into one. Two-input adds are what keeps yosys on carry
// chains instead of its multi-operand compressor trees (reference/fpga.md).
//
// Transformations:
//   root := add/sub/neg whose value is used by a non-sum op, an output, or more than once
//   leaves(root) := the signed non-sum operands reached through single-use add/sub/neg
//   constants among the leaves -> one constant (their exact sum)
//   repeat: take the two leaves that are ready earliest (by the pipeline's depth rule: +1 for
//     every multiply, adder and saturation on the way), ties by value number, and pair them:
//     (+a, +b) -> +add(a, b);  (+a, -b) -> +sub(a, b);  (-a, +b) -> +sub(b, a);  (-a, -b) ->
//     -add(a, b)
// Pairing by readiness (Huffman's rule on arrival times) gives the least depth for the given
// arrivals, and so the fewest pipeline registers waiting for late products.
//
// With preAddIntoMul (targets whose DSP has a pre-adder that yosys packs only for "+", such as
// the DSP48E1), a tree with mixed signs that feeds a multiply and has two or more positive
// leaves ends in an add instead: the latest positive leaf is held back, the rest is paired as
// above (it still holds a positive leaf, so it comes out positive), and the two are added.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

#include <algorithm>
#include <optional>
#include <queue>

namespace shiftlaw::passes {

using namespace ir;

namespace {

bool isSum(OpKind k) {
  return k == OpKind::Add || k == OpKind::Sub || k == OpKind::Neg;
}

struct Leaf {
  ValueId value; // in the old module
  bool negative;
};

} // namespace

Module balanceSums(const Module& m, bool preAddIntoMul) {
  std::vector<uint32_t> uses = useCounts(m);
  std::vector<bool> root(m.size(), false), feedsMul(m.size(), false);
  for (const Op& op : m.ops)
    if (op.kind == OpKind::Mul)
      for (ValueId v : {op.a, op.b})
        feedsMul[v.index] = true;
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
      if (op.kind == OpKind::Neg)
        stack.push_back({op.a, !l.negative});
      else {
        stack.push_back({op.b, op.kind == OpKind::Sub ? !l.negative : l.negative});
        stack.push_back({op.a, l.negative});
      }
    }
    return leaves;
  };

  std::vector<ValueId> map(m.size());
  Module out = emptyLike(m);
  Builder b(out);
  std::vector<int> depth; // of values in `out`, by the pipeline's rule
  auto depthOf = [&](ValueId v) {
    const Op& op = out.op(v);
    if (op.kind == OpKind::Const) return -1;
    if (op.kind == OpKind::Input) return 1;
    int d = 0;
    for (ValueId x : {op.a, op.b})
      if (x.valid()) d = std::max(d, depth[x.index]);
    return d + (producesRegister(out, op) ? 1 : 0);
  };
  auto made = [&](ValueId v) {
    if (depth.size() <= v.index) depth.resize(v.index + 1, 0);
    depth[v.index] = depthOf(v);
    return v;
  };
  for (uint32_t i = 0; i < m.size(); ++i) {
    Op op = m.ops[i];
    if (interior[i]) continue;
    if (!root[i]) {
      if (op.a.valid()) op.a = map[op.a.index];
      if (op.b.valid()) op.b = map[op.b.index];
      ValueId v = keep(b, op);
      map[i] = v.valid() ? made(v) : v;
      continue;
    }
    struct Item {
      int depth;
      uint32_t seq;
      ValueId value;
      bool negative;
    };
    std::vector<Item> items;
    uint32_t seq = 0;
    // Constants: summed exactly at the finest frac among them.
    __int128 constSum = 0;
    int constFrac = INT32_MIN;
    bool haveConst = false;
    std::vector<std::pair<__int128, int>> consts;
    for (const Leaf& l : collect(i)) {
      const Op& leaf = m.op(l.value);
      if (leaf.kind == OpKind::Const) {
        consts.push_back({l.negative ? -__int128(leaf.imm0) : __int128(leaf.imm0), leaf.type.frac});
        constFrac = std::max(constFrac, leaf.type.frac);
        haveConst = true;
        continue;
      }
      ValueId v = map[l.value.index];
      items.push_back({depth[v.index], seq++, v, l.negative});
    }
    if (haveConst) {
      bool fits = constFrac - std::min_element(consts.begin(), consts.end(),
                                               [](auto& x, auto& y) { return x.second < y.second; })
                                  ->second <
                  60;
      for (auto [v, f] : consts) {
        if (!fits) break;
        __int128 scaled = v * (__int128(1) << (constFrac - f));
        constSum += scaled;
        if (constSum > INT64_MAX || constSum < -INT64_MAX) fits = false;
      }
      if (fits) {
        if (constSum != 0 || items.empty()) {
          ValueId c = made(b.constant(static_cast<int64_t>(constSum < 0 ? -constSum : constSum),
                                      constFrac, op.name + "_const"));
          items.push_back({-1, seq++, c, constSum < 0});
        }
      } else {
        for (auto [v, f] : consts) {
          ValueId c = made(b.constant(static_cast<int64_t>(v < 0 ? -v : v), f, op.name + "_const"));
          items.push_back({-1, seq++, c, v < 0});
        }
      }
    }
    // Ties go by value number, not by position in the old tree, so the result depends only on
    // the multiset of leaves: the pass is idempotent.
    auto later = [](const Item& x, const Item& y) {
      if (x.depth != y.depth) return x.depth > y.depth;
      if (x.value.index != y.value.index) return x.value.index > y.value.index;
      return x.seq > y.seq;
    };
    // The pre-adder form: hold back the latest positive leaf for a final add.
    std::optional<Item> heldBack;
    if (preAddIntoMul && feedsMul[i]) {
      auto positives =
          std::count_if(items.begin(), items.end(), [](auto& x) { return !x.negative; });
      bool mixed = positives > 0 && positives < static_cast<long>(items.size());
      if (mixed && positives >= 2) {
        auto latest = std::min_element(items.begin(), items.end(), [&](auto& x, auto& y) {
          if (x.negative != y.negative) return !x.negative; // positives first
          return later(x, y);
        });
        heldBack = *latest;
        items.erase(latest);
      }
    }
    std::priority_queue<Item, std::vector<Item>, decltype(later)> ready(later, items);
    const std::string& name = op.name;
    while (ready.size() > 1) {
      Item x = ready.top();
      ready.pop();
      Item y = ready.top();
      ready.pop();
      ValueId v;
      bool negative = false;
      if (x.negative == y.negative) {
        v = b.add(x.value, y.value, name);
        negative = x.negative;
      } else if (!x.negative) {
        v = b.sub(x.value, y.value, name);
      } else {
        v = b.sub(y.value, x.value, name);
      }
      made(v);
      ready.push({depth[v.index], seq++, v, negative});
    }
    Item last = ready.top();
    if (heldBack) {
      map[i] = made(b.add(last.value, heldBack->value, name));
      continue;
    }
    map[i] = last.negative ? made(b.neg(last.value, name)) : last.value;
  }
  return out;
}

} // namespace shiftlaw::passes
