// A reference interpreter for the IR at any stage (cmul and reg included), written
// independently of runtime/tape.cpp so the two can check each other. Values are __int128.
#pragma once

#include "compiler/ir/ir.h"

#include <vector>

namespace shiftlaw::testing {

using i128 = __int128;

inline i128 floorShift(i128 x, int d) {
  i128 p = i128(1) << d;
  i128 q = x / p;
  if (x % p != 0 && x < 0) --q;
  return q;
}

/// Evaluates `m` on port integers `in`; returns every op's value (outputs: 0) in `all` and the
/// output port integers as the result.
inline std::vector<i128> interpret(const ir::Module& m, const std::vector<int64_t>& in,
                                   std::vector<i128>* all = nullptr) {
  using ir::OpKind;
  std::vector<i128> v(m.size(), 0);
  std::vector<i128> out(m.outputs.size(), 0);
  auto frac = [&](ir::ValueId id) { return m.op(id).type.frac; };
  auto align = [&](ir::ValueId id, int to) { return v[id.index] * (i128(1) << (to - frac(id))); };
  for (uint32_t i = 0; i < m.size(); ++i) {
    const ir::Op& op = m.ops[i];
    switch (op.kind) {
    case OpKind::Input:
      v[i] = in[static_cast<size_t>(op.imm0)];
      break;
    case OpKind::Const:
      v[i] = op.imm0;
      break;
    case OpKind::Add:
      v[i] = align(op.a, op.type.frac) + align(op.b, op.type.frac);
      break;
    case OpKind::Sub:
      v[i] = align(op.a, op.type.frac) - align(op.b, op.type.frac);
      break;
    case OpKind::Neg:
      v[i] = -v[op.a.index];
      break;
    case OpKind::CSign:
      v[i] = v[op.b.index] < 0 ? -v[op.a.index] : v[op.a.index];
      break;
    case OpKind::Mul:
      v[i] = v[op.a.index] * v[op.b.index];
      break;
    case OpKind::CMul: {
      i128 p = v[op.a.index] * op.imm0;
      v[i] = op.imm1 > 0 ? p * (i128(1) << op.imm1) : p;
      break;
    }
    case OpKind::Shift:
    case OpKind::Reg:
      v[i] = v[op.a.index];
      break;
    case OpKind::Trunc: {
      int d = frac(op.a) - static_cast<int>(op.imm0);
      v[i] = d > 0 ? floorShift(v[op.a.index] + op.imm1, d) : v[op.a.index] * (i128(1) << -d);
      break;
    }
    case OpKind::Sat: {
      i128 x = v[op.a.index];
      v[i] = x < op.imm0 ? op.imm0 : x > op.imm1 ? op.imm1 : x;
      break;
    }
    case OpKind::Lookup: {
      const auto& table = m.tables[static_cast<size_t>(op.imm0)].values;
      i128 size = static_cast<i128>(table.size());
      int indexFrac = m.tables[static_cast<size_t>(op.imm0)].indexFrac;
      i128 index = align(op.a, indexFrac);
      i128 at = ((index % size) + size) % size; // the index's low address bits
      v[i] = table[static_cast<size_t>(at)];
      break;
    }
    case OpKind::LowBits: {
      i128 p = i128(1) << op.imm0;
      i128 x = align(op.a, op.type.frac);
      v[i] = ((x % p) + p) % p;
      break;
    }
    case OpKind::Approx:
      v[i] = v[op.b.index];
      break;
    case OpKind::Output:
      out[static_cast<size_t>(op.imm0)] = v[op.a.index];
      break;
    }
  }
  if (all) *all = v;
  return out;
}

} // namespace shiftlaw::testing
