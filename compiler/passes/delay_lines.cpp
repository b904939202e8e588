// delay-lines: long register chains become block-RAM delay lines.
//
// Requires: pipelined (the pipeline pass's shared reg chains). Guarantees: the numbers and the
// timing do not change; a stretch of k >= kMinCycles chained regs with no reader in between is
// one reg with imm0 = k cycles, which the Verilog writes as a ring buffer in one 4-Kbit block RAM
// per 16 bits of width (iCE40 SB_RAM40_4K, 256 x 16); at most `blockRams` of them, less what
// the function tables take.
//
// iCE40 has no shift-register LUTs: a 16-bit value delayed 6 cycles is 96 flip-flops, each a
// logic cell of its own. In a block RAM it is one EBR, and the ring buffer's write pointer is
// shared by all lines; each line adds only its read address (the pointer minus k - 1). The
// thesis law delays its three inputs 3 to 6 cycles to meet the Horner products: most of its
// delay bits. Stretches are converted largest first while blocks remain.
#include "compiler/passes/function_table.h"
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

#include <algorithm>

namespace shiftlaw::passes {

using namespace ir;

namespace {

constexpr int kMinCycles = 3;   // shorter chains cost less in flip-flops than in addressing
constexpr int kMinBits = 40;    // width x cycles below this stays in flip-flops
constexpr int kBlockWidth = 16; // bits of one SB_RAM40_4K word at 256 words

struct Stretch {
  uint32_t from, to; ///< the value delayed, and the last reg of the stretch (replaced)
  int cycles, width;
  std::vector<uint32_t> dropped; ///< the regs in between, and `to` itself
};

} // namespace

int delayLineBlocks(int width) {
  return (width + kBlockWidth - 1) / kBlockWidth;
}

Module delayLines(const Module& m, int blockRams, int* used) {
  size_t n = m.size();
  for (const Op& op : m.ops) // the function tables' blocks come first
    if (op.kind == OpKind::Lookup)
      blockRams -= romBlocks4K(m.tables[static_cast<size_t>(op.imm0)].values.size(), op.type.width);
  std::vector<std::vector<uint32_t>> readers(n);
  for (uint32_t i = 0; i < n; ++i)
    for (ValueId v : {m.ops[i].a, m.ops[i].b})
      if (v.valid()) readers[v.index].push_back(i);
  auto nextReg = [&](uint32_t v) -> int64_t {
    for (uint32_t r : readers[v])
      if (m.ops[r].kind == OpKind::Reg && m.ops[r].imm0 == 0) return r;
    return -1;
  };
  auto tapped = [&](uint32_t v) { // read by something other than the chain's next reg
    for (uint32_t r : readers[v])
      if (m.ops[r].kind != OpKind::Reg) return true;
    return false;
  };
  // Every chain, cut at its taps into stretches.
  std::vector<Stretch> stretches;
  for (uint32_t v = 0; v < n; ++v) {
    bool chainStart = m.ops[v].kind != OpKind::Reg || m.ops[v].imm0 != 0;
    if (!chainStart || nextReg(v) < 0) continue;
    Stretch s{v, v, 0, m.ops[v].type.width, {}};
    for (int64_t r = nextReg(v); r >= 0; r = nextReg(static_cast<uint32_t>(r))) {
      uint32_t reg = static_cast<uint32_t>(r);
      s.dropped.push_back(reg);
      ++s.cycles;
      s.to = reg;
      if (tapped(reg) || nextReg(reg) < 0 || s.cycles == kMaxDelayLineCycles) {
        if (s.cycles >= kMinCycles && s.cycles * s.width >= kMinBits) stretches.push_back(s);
        s = Stretch{reg, reg, 0, s.width, {}};
      }
    }
  }
  // The most flip-flops per block first; ties in program order (deterministic).
  std::stable_sort(stretches.begin(), stretches.end(), [](const Stretch& a, const Stretch& b) {
    return static_cast<double>(a.cycles) * a.width / delayLineBlocks(a.width) >
           static_cast<double>(b.cycles) * b.width / delayLineBlocks(b.width);
  });
  std::vector<int64_t> lineAt(n, -1); // the stretch's cycles, at its last reg
  std::vector<uint32_t> source(n, 0);
  std::vector<char> gone(n, 0);
  int blocks = 0;
  for (const Stretch& s : stretches) {
    if (blocks + delayLineBlocks(s.width) > blockRams) continue;
    blocks += delayLineBlocks(s.width);
    for (uint32_t r : s.dropped)
      gone[r] = 1;
    gone[s.to] = 0;
    lineAt[s.to] = s.cycles;
    source[s.to] = s.from;
  }
  if (used) *used = blocks;
  if (blocks == 0) return m;
  std::vector<ValueId> map(n);
  uint32_t index = 0;
  return rebuild(m, [&](Builder& b, Op op) -> ValueId {
    uint32_t i = index++;
    if (lineAt[i] > 0) {
      op.a = map[source[i]];
      op.imm0 = lineAt[i];
    }
    ValueId v = gone[i] ? ValueId{} : keep(b, op);
    map[i] = v;
    return v;
  });
}

} // namespace shiftlaw::passes
