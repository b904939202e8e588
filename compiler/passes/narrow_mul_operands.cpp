// narrow-mul-operands: fits every multiplier operand into the target's DSP ports.
//
// Requires: nothing. Guarantees: each mul's operands, by their sound integer ranges, fit
// widthA x widthB signed bits (in one orientation or the other); widths of everything else are
// unchanged. Not bit-exact: it inserts floors, which the error analysis accounts for, so it runs
// inside the precision search.
//
// Transformations:
//   mul(a, b) with a wider than its port -> mul(trunc(a, frac_a - excess), b)
// The orientation (which operand takes the wider port) is the one that drops fewer bits.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

namespace shiftlaw::passes {

using namespace ir;

namespace {
int bitsFor(__int128 lo, __int128 hi) {
  int w = 1;
  while (w < 127 && (lo < -(__int128(1) << (w - 1)) || hi > (__int128(1) << (w - 1)) - 1))
    ++w;
  return w;
}
} // namespace

Module narrowMulOperands(const Module& m, int widthA, int widthB, int* narrowed) {
  if (widthA >= 64 && widthB >= 64) return m;
  std::vector<IntRange> ranges = rangeAnalysis(m);
  std::vector<int> width(m.size());
  for (uint32_t i = 0; i < m.size(); ++i)
    width[i] = std::max(2, bitsFor(ranges[i].lo, ranges[i].hi));
  int count = 0;
  uint32_t index = 0;
  Module out = rebuild(m, [&](Builder& b, Op op) -> ValueId {
    const Op& old = m.ops[index++];
    // A function table's interpolation multiply is exact by design: its bound (the approx op)
    // counts no floor, so it is never narrowed; split-wide-products or the synthesiser take it.
    auto inTable = [&](ValueId v) {
      OpKind k = m.op(v).kind;
      return k == OpKind::Lookup || k == OpKind::LowBits;
    };
    if (op.kind != OpKind::Mul || inTable(old.a) || inTable(old.b)) return keep(b, op);
    int wa = width[old.a.index], wb = width[old.b.index];
    auto excess = [](int w, int limit) { return std::max(0, w - limit); };
    int straight = excess(wa, widthA) + excess(wb, widthB),
        swapped = excess(wa, widthB) + excess(wb, widthA);
    int limitA = straight <= swapped ? widthA : widthB,
        limitB = straight <= swapped ? widthB : widthA;
    auto fit = [&](ValueId v, int w, int limit) {
      int drop = excess(w, limit);
      if (drop == 0) return v;
      ++count;
      const Op& src = b.op(v);
      return b.trunc(v, src.type.frac - drop, 0, src.name.empty() ? "" : src.name + "_narrow");
    };
    if (old.a == old.b) {
      ValueId a = fit(op.a, wa, std::min(limitA, limitB));
      return b.mul(a, a, op.name);
    }
    return b.mul(fit(op.a, wa, limitA), fit(op.b, wb, limitB), op.name);
  });
  if (narrowed) *narrowed = count;
  return out;
}

} // namespace shiftlaw::passes
