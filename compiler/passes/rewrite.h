// The one traversal every rewriting pass shares: rebuild a module op by op, in order, through
// a hash-consing Builder. `rewriteOp(builder, op)` receives the op with its operands already
// mapped into the new module and returns the new value that replaces it.
#pragma once

#include "compiler/ir/ir.h"

namespace shiftlaw::passes {

/// A module with m's header (its name, ports, tables and stage) and no ops: where every
/// rewrite starts, including the passes whose traversal is their own (balance-sums, pipeline).
inline ir::Module emptyLike(const ir::Module& m) {
  ir::Module out;
  out.top = m.top;
  out.inputs = m.inputs;
  out.outputs = m.outputs;
  out.tables = m.tables;
  out.stage = m.stage;
  return out;
}

template <typename RewriteOp> ir::Module rebuild(const ir::Module& m, RewriteOp&& rewriteOp) {
  ir::Module out = emptyLike(m);
  ir::Builder b(out);
  std::vector<ir::ValueId> map(m.size());
  for (uint32_t i = 0; i < m.size(); ++i) {
    ir::Op op = m.ops[i];
    if (op.a.valid()) op.a = map[op.a.index];
    if (op.b.valid()) op.b = map[op.b.index];
    map[i] = rewriteOp(b, op);
  }
  return out;
}

/// The default for ops a pass leaves alone.
inline ir::ValueId keep(ir::Builder& b, const ir::Op& op) {
  if (op.kind == ir::OpKind::Output) {
    b.output(static_cast<int>(op.imm0), op.a);
    return {};
  }
  return b.create(op);
}

} // namespace shiftlaw::passes
