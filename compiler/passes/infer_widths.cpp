// infer-widths: sizes every value so that nothing can overflow for any input in range.
//
// Requires: nothing (runs on any module). Guarantees: every width is the fewest two's-complement
// bits holding the value's sound integer range; every aligned add/sub operand fits 64 bits.
//
// The range analysis is exact interval arithmetic on the integer representations, in __int128
// (operands are at most 64 bits, so products cannot overflow it):
//   add/sub: [a.lo 2^sa +- b.., ...] with sa = f - fa;   mul: the four corner products
//   (the square of one value: [0, max^2] or [min^2, max^2]);   shift: unchanged integers;
//   trunc to d fewer bits: floor((x + offset) / 2^d);   sat: the clamped endpoints;
//   lookup: the table's extremes;   lowbits k: [0, 2^k - 1];   approx: its implementation's;
//   csign: [min(lo, -hi), max(hi, -lo)] (csign(a, a) = |a|: its magnitudes);   z - csign(c, z) (a
//   CORDIC angle step): z - c over z's non-negative part joined with z + c over its negative part.
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::passes {

using namespace ir;

namespace {

using i128 = __int128;

i128 floorDiv2(i128 x, int d) {
  return x >= 0 ? x >> d : -((-x + ((i128(1) << d) - 1)) >> d);
}

int bitsFor(i128 lo, i128 hi) {
  int w = 1;
  while (w < 127 && (lo < -(i128(1) << (w - 1)) || hi > (i128(1) << (w - 1)) - 1))
    ++w;
  return w;
}

[[noreturn]] void tooWide(const Op& op, uint32_t index, int bits) {
  userError(nullptr, {}, "E-width",
            fmt::format("intermediate value '{}' (%{}) needs {} bits, more than the 64 the "
                        "datapath and the C model support; use fewer --frac-bits or a larger "
                        "--max-error",
                        op.name.empty() ? "?" : op.name, index, bits));
}

i128 shiftUp(i128 x, int s, const Op& op, uint32_t index) {
  if (s == 0) return x;
  i128 mag = x < 0 ? -x : x;
  if (s > 62 || (mag >> (126 - s)) != 0) tooWide(op, index, 128);
  return x * (i128(1) << s);
}

} // namespace

std::vector<IntRange> rangeAnalysis(const Module& m) {
  std::vector<IntRange> r(m.size(), IntRange{0, 0});
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    auto checked = [&](IntRange v) {
      int bits = bitsFor(v.lo, v.hi);
      if (bits > 64) tooWide(op, i, bits);
      return v;
    };
    auto aligned = [&](ValueId v, int frac) {
      IntRange x = r[v.index];
      int s = frac - m.op(v).type.frac;
      IntRange out{shiftUp(x.lo, s, op, i), shiftUp(x.hi, s, op, i)};
      return checked(out);
    };
    switch (op.kind) {
    case OpKind::Input: {
      int w = m.inputs[static_cast<size_t>(op.imm0)].format.width;
      r[i] = {-(i128(1) << (w - 1)), (i128(1) << (w - 1)) - 1};
      break;
    }
    case OpKind::Const:
      r[i] = {op.imm0, op.imm0};
      break;
    case OpKind::Add: {
      IntRange a = aligned(op.a, op.type.frac), b = aligned(op.b, op.type.frac);
      r[i] = checked({a.lo + b.lo, a.hi + b.hi});
      break;
    }
    case OpKind::Sub: {
      IntRange a = aligned(op.a, op.type.frac), b = aligned(op.b, op.type.frac);
      r[i] = checked({a.lo - b.hi, a.hi - b.lo});
      const Op& t = m.op(op.b);
      if (t.kind == OpKind::CSign && t.b == op.a && m.op(t.a).kind == OpKind::Const) {
        // A CORDIC angle step z - sign(z) c moves z towards zero: its two halves apart.
        i128 c = aligned(t.a, op.type.frac).lo;
        IntRange step{INT64_MAX, INT64_MIN};
        if (a.hi >= 0) step = {std::max<i128>(a.lo, 0) - c, a.hi - c};
        if (a.lo < 0)
          step = {std::min(step.lo, a.lo + c), std::max(step.hi, std::min<i128>(a.hi, -1) + c)};
        r[i] = checked(step);
      }
      break;
    }
    case OpKind::Neg:
      r[i] = checked({-r[op.a.index].hi, -r[op.a.index].lo});
      break;
    case OpKind::CSign: {
      IntRange a = r[op.a.index];
      r[i] = checked({std::min(a.lo, -a.hi), std::max(a.hi, -a.lo)});
      if (op.a == op.b) // |a|
        r[i] = a.lo >= 0  ? a
               : a.hi < 0 ? IntRange{-a.hi, -a.lo}
                          : IntRange{0, std::max(a.hi, -a.lo)};
      break;
    }
    case OpKind::Mul: {
      IntRange a = r[op.a.index], b = r[op.b.index];
      if (op.a == op.b) {
        i128 lo2 = a.lo * a.lo, hi2 = a.hi * a.hi;
        i128 lo = (a.lo <= 0 && a.hi >= 0) ? 0 : std::min(lo2, hi2);
        r[i] = checked({lo, std::max(lo2, hi2)});
      } else {
        i128 c[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
        r[i] = checked({*std::min_element(c, c + 4), *std::max_element(c, c + 4)});
      }
      break;
    }
    case OpKind::CMul: {
      IntRange a = r[op.a.index];
      int s = static_cast<int>(std::max<int64_t>(op.imm1, 0));
      i128 p1 = shiftUp(a.lo * op.imm0, s, op, i), p2 = shiftUp(a.hi * op.imm0, s, op, i);
      r[i] = checked({std::min(p1, p2), std::max(p1, p2)});
      break;
    }
    case OpKind::Shift:
    case OpKind::Reg:
      r[i] = r[op.a.index];
      break;
    case OpKind::Trunc: {
      IntRange a = r[op.a.index];
      int d = m.op(op.a).type.frac - static_cast<int>(op.imm0);
      if (d > 0)
        r[i] = checked({floorDiv2(a.lo + op.imm1, d), floorDiv2(a.hi + op.imm1, d)});
      else
        r[i] = checked({shiftUp(a.lo, -d, op, i), shiftUp(a.hi, -d, op, i)});
      break;
    }
    case OpKind::Sat: {
      IntRange a = r[op.a.index];
      auto clamp = [&](i128 x) { return std::min<i128>(std::max<i128>(x, op.imm0), op.imm1); };
      r[i] = {clamp(a.lo), clamp(a.hi)};
      break;
    }
    case OpKind::Lookup: {
      const auto& values = m.tables[static_cast<size_t>(op.imm0)].values;
      auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      r[i] = {*lo, *hi};
      break;
    }
    case OpKind::LowBits:
      r[i] = {0, (i128(1) << op.imm0) - 1};
      break;
    case OpKind::Approx:
      r[i] = r[op.b.index];
      break;
    case OpKind::Output:
      break;
    }
  }
  return r;
}

Module inferWidths(const Module& m) {
  std::vector<IntRange> ranges = rangeAnalysis(m);
  uint32_t index = 0;
  Module out = rebuild(m, [&](Builder& b, Op op) -> ValueId {
    const IntRange& r = ranges[index++];
    if (op.kind == OpKind::Input)
      op.type.width = m.inputs[static_cast<size_t>(op.imm0)].format.width;
    else if (op.kind == OpKind::Sat)
      op.type.width = std::max(op.type.width, bitsFor(r.lo, r.hi));
    else if (op.kind != OpKind::Output)
      op.type.width = std::max(2, bitsFor(r.lo, r.hi));
    return keep(b, op);
  });
  out.stage.widthsInferred = true;
  return out;
}

} // namespace shiftlaw::passes
