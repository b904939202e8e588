// The pipeline's schedule, with the fewest delay-register bits at the minimum latency.
//
// A value v valid at level l(v) and read at levels up to need(v) costs width(v) (need(v) - l(v))
// register bits: one chain, shared by every reader. The as-soon-as-possible schedule computes
// everything early and so delays results, which are often wider than what they came from: in
// the thesis law the linear part -y - 1.25 z waited four cycles at 19 bits while y and z were
// delayed anyway for the multiplies. Moving it to the end costs nothing and saves 76 bits.
//
// The problem is min-area retiming (an LP whose constraints are differences, so integral). A
// descent solves it well enough here: a move shifts one op by one cycle together with what
// the move pushes (readers that would see it too late, operands that would arrive too late,
// and ops glued to it), and is kept when the total falls. Started from both the ASAP and the
// ALAP schedule, the better result wins. Glued: a sat stays one cycle after its operand (its
// compares are registered beside that operand, early-compares), an approx at its implementation.
#include "compiler/passes/pipeline_schedule.h"

#include <algorithm>
#include <optional>

namespace shiftlaw::passes {

using namespace ir;

int pipelineCost(const Module& m, const Op& op) {
  if (!producesRegister(m, op)) return 0;
  return op.kind == OpKind::Mul && op.binding.portA > 0 ? 2 : 1;
}

namespace {

constexpr int kConstant = -1;

class Scheduler {
public:
  Scheduler(const Module& m, bool quick)
      : m_(m), quick_(quick), n_(m.size()), readers_(n_), cost_(n_) {
    for (uint32_t i = 0; i < n_; ++i) {
      const Op& op = m.ops[i];
      cost_[i] = pipelineCost(m, op);
      for (ValueId v : timingOperands(op))
        readers_[v.index].push_back(i);
    }
  }

  PipelineSchedule run() {
    std::vector<int> asap = earliest();
    latency_ = 1;
    for (uint32_t i = 0; i < n_; ++i)
      if (m_.ops[i].kind == OpKind::Output) latency_ = std::max(latency_, asap[m_.ops[i].a.index]);
    std::vector<int> fromAsap = descend(asap);
    std::vector<int> fromAlap = descend(latest(asap));
    PipelineSchedule s;
    s.asapDelayBits = bits(asap);
    long a = bits(fromAsap), b = bits(fromAlap);
    s.level = b < a ? fromAlap : fromAsap;
    s.delayBits = std::min(a, b);
    s.latency = latency_;
    return s;
  }

private:
  // The operands whose timing an op depends on: an approx's argument is read by the error
  // analysis only.
  std::vector<ValueId> timingOperands(const Op& op) const {
    std::vector<ValueId> v;
    if (op.kind == OpKind::Approx) {
      v.push_back(op.b);
      return v;
    }
    for (ValueId x : {op.a, op.b})
      if (x.valid()) v.push_back(x);
    return v;
  }
  bool glued(const Op& op) const { return op.kind == OpKind::Sat || op.kind == OpKind::Approx; }
  ValueId glueOperand(const Op& op) const { return op.kind == OpKind::Approx ? op.b : op.a; }

  std::vector<int> earliest() const {
    std::vector<int> l(n_, kConstant);
    for (uint32_t i = 0; i < n_; ++i) {
      const Op& op = m_.ops[i];
      if (op.kind == OpKind::Const || op.kind == OpKind::Output) continue;
      if (op.kind == OpKind::Input) {
        l[i] = 1;
        continue;
      }
      int operands = kConstant;
      for (ValueId v : timingOperands(op))
        operands = std::max(operands, l[v.index]);
      // Wiring on constants is a constant; logic on them is registered once, at level 1.
      l[i] = operands == kConstant && cost_[i] == 0 ? kConstant : std::max(operands, 0) + cost_[i];
    }
    return l;
  }

  // Each op as late as its readers allow, then glued ops back beside what they are glued to.
  std::vector<int> latest(const std::vector<int>& asap) const {
    std::vector<int> l = asap;
    for (uint32_t i = n_; i-- > 0;) {
      if (!movable(i, asap)) continue;
      int hi = latency_;
      for (uint32_t r : readers_[i])
        hi = std::min(hi, m_.ops[r].kind == OpKind::Output ? latency_ : l[r] - cost_[r]);
      l[i] = std::max(hi, asap[i]);
    }
    for (uint32_t i = 0; i < n_; ++i)
      if (glued(m_.ops[i]) && l[glueOperand(m_.ops[i]).index] != kConstant)
        l[i] = l[glueOperand(m_.ops[i]).index] + cost_[i];
    return l;
  }

  bool movable(uint32_t i, const std::vector<int>& l) const {
    OpKind k = m_.ops[i].kind;
    return k != OpKind::Input && k != OpKind::Const && k != OpKind::Output && l[i] != kConstant;
  }

  // A shift is delayed as its operand, shifted again at the far end (the same bits, so never
  // more of them, and the operand's chain is often there already): its readers' demand is
  // its operand's.
  long bits(const std::vector<int>& l) const {
    std::vector<int> need(n_, 0);
    for (uint32_t i = 0; i < n_; ++i) {
      need[i] = l[i];
      for (uint32_t r : readers_[i])
        need[i] = std::max(need[i], m_.ops[r].kind == OpKind::Output ? latency_ : l[r] - cost_[r]);
    }
    long total = 0;
    for (uint32_t i = n_; i-- > 0;) {
      const Op& op = m_.ops[i];
      if (l[i] == kConstant || op.kind == OpKind::Output) continue;
      if (delaysAsOperand(op, l)) {
        need[op.a.index] = std::max(need[op.a.index], need[i]);
        continue;
      }
      total += static_cast<long>(op.type.width) * (need[i] - l[i]);
    }
    return total;
  }
  bool delaysAsOperand(const Op& op, const std::vector<int>& l) const {
    return op.kind == OpKind::Shift && l[op.a.index] != kConstant;
  }

  // The ops that move with op `start` by `delta` cycles, or nothing if a fixed op would.
  std::optional<std::vector<uint32_t>> closure(uint32_t start, int delta,
                                               const std::vector<int>& l) const {
    std::vector<char> in(n_, 0);
    std::vector<uint32_t> moved, work{start};
    in[start] = 1;
    auto add = [&](uint32_t x) {
      if (!in[x]) in[x] = 1, work.push_back(x);
    };
    while (!work.empty()) {
      uint32_t x = work.back();
      work.pop_back();
      if (!movable(x, l)) return std::nullopt;
      moved.push_back(x);
      const Op& op = m_.ops[x];
      if (glued(op) && l[glueOperand(op).index] != kConstant) add(glueOperand(op).index);
      for (uint32_t r : readers_[x]) {
        const Op& reader = m_.ops[r];
        if (reader.kind == OpKind::Output) {
          if (l[x] + delta > latency_) return std::nullopt;
        } else if (glued(reader) && glueOperand(reader).index == x) {
          add(r);
        } else if (delta > 0 && l[r] - cost_[r] < l[x] + delta) {
          add(r);
        }
      }
      if (delta < 0)
        for (ValueId v : timingOperands(op))
          if (l[v.index] != kConstant && l[x] + delta - cost_[x] < l[v.index]) add(v.index);
    }
    return moved;
  }

  std::vector<int> descend(std::vector<int> l) const {
    long current = bits(l);
    for (int sweep = 0; sweep < (quick_ ? 0 : 200); ++sweep) {
      bool improved = false;
      for (uint32_t i = 0; i < n_; ++i)
        for (int delta : {+1, -1}) {
          if (!movable(i, l)) continue;
          auto group = closure(i, delta, l);
          if (!group) continue;
          for (uint32_t x : *group)
            l[x] += delta;
          long candidate = bits(l);
          if (candidate < current) {
            current = candidate;
            improved = true;
          } else {
            for (uint32_t x : *group)
              l[x] -= delta;
          }
        }
      if (!improved) break;
    }
    return l;
  }

  const Module& m_;
  bool quick_;
  uint32_t n_;
  std::vector<std::vector<uint32_t>> readers_;
  std::vector<int> cost_;
  int latency_ = 1;
};

} // namespace

PipelineSchedule schedulePipeline(const Module& m, bool quick) {
  return Scheduler(m, quick).run();
}

} // namespace shiftlaw::passes
