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

#include "support/diagnostics.h"

#include <algorithm>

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

  // The ops that move with op `start` by `delta` cycles (into `moved`), or false if a fixed op
  // would. `in` is all zero on entry and on return: the descent tries every op, so a fresh
  // array a try would make the schedule quadratic in the module.
  bool closure(uint32_t start, int delta, const std::vector<int>& l, std::vector<char>& in,
               std::vector<uint32_t>& moved, std::vector<uint32_t>& work) const {
    moved.clear();
    work.assign(1, start);
    in[start] = 1;
    auto add = [&](uint32_t x) {
      if (!in[x]) in[x] = 1, work.push_back(x);
    };
    auto done = [&](bool ok) {
      for (uint32_t x : moved)
        in[x] = 0;
      for (uint32_t x : work)
        in[x] = 0;
      return ok;
    };
    while (!work.empty()) {
      uint32_t x = work.back();
      work.pop_back();
      if (!movable(x, l)) {
        in[x] = 0;
        return done(false);
      }
      moved.push_back(x);
      const Op& op = m_.ops[x];
      if (glued(op) && l[glueOperand(op).index] != kConstant) add(glueOperand(op).index);
      for (uint32_t r : readers_[x]) {
        const Op& reader = m_.ops[r];
        if (reader.kind == OpKind::Output) {
          if (l[x] + delta > latency_) return done(false);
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
    return done(true);
  }

  // The descent's trial moves are judged by what they change, not by recounting every op
  // (which made the 18,564-term expansion spend 13 s here): a move changes the levels of its
  // group, so the demand of the group, its operands and, through shifts, theirs. Ledger holds
  // each op's demand and cost under the current schedule; try() prices a move against it and
  // keeps or undoes it, with bits() as the definition it agrees with to the bit.
  struct Ledger {
    std::vector<int> need;
    std::vector<long> cost;
    long total = 0;
  };

  // Op i's demand: its own level, what its readers need, and what a shift that delays as it
  // does demands (bits()'s need, ops read only by later ops).
  int demand(uint32_t i, const std::vector<int>& l, const std::vector<int>& need) const {
    int d = l[i];
    for (uint32_t r : readers_[i]) {
      const Op& reader = m_.ops[r];
      d = std::max(d, reader.kind == OpKind::Output ? latency_ : l[r] - cost_[r]);
      if (reader.kind != OpKind::Output && l[r] != kConstant && delaysAsOperand(reader, l) &&
          reader.a.index == i)
        d = std::max(d, need[r]);
    }
    return d;
  }
  long costOf(uint32_t i, const std::vector<int>& l, int need) const {
    const Op& op = m_.ops[i];
    if (l[i] == kConstant || op.kind == OpKind::Output || delaysAsOperand(op, l)) return 0;
    return static_cast<long>(op.type.width) * (need - l[i]);
  }
  Ledger ledger(const std::vector<int>& l) const {
    Ledger g{std::vector<int>(n_), std::vector<long>(n_), 0};
    for (uint32_t i = n_; i-- > 0;) {
      g.need[i] = demand(i, l, g.need);
      g.cost[i] = costOf(i, l, g.need[i]);
      g.total += g.cost[i];
    }
    return g;
  }

  // Moves `group` by delta in l; keeps it (updating g) when the total falls, else undoes it.
  struct Update {
    uint32_t op;
    int oldNeed;
    long cost;
  };
  bool tryMove(const std::vector<uint32_t>& group, int delta, std::vector<int>& l, Ledger& g,
               std::vector<char>& mark, std::vector<uint32_t>& touched,
               std::vector<Update>& updates) const {
    for (uint32_t x : group)
      l[x] += delta;
    // What can change: the group, its operands, the shifts reading it (whether they delay as
    // their operand), and through shifts their operands in turn: processed latest first, so a
    // shift's demand is new before its operand reads it.
    touched.clear();
    auto touch = [&](uint32_t i) {
      if (!mark[i]) mark[i] = 1, touched.push_back(i);
    };
    for (uint32_t x : group) {
      touch(x);
      for (ValueId v : timingOperands(m_.ops[x]))
        touch(v.index);
      for (uint32_t r : readers_[x])
        if (m_.ops[r].kind == OpKind::Shift) touch(r);
    }
    std::make_heap(touched.begin(), touched.end());
    updates.clear();
    long change = 0;
    while (!touched.empty()) {
      std::pop_heap(touched.begin(), touched.end());
      uint32_t i = touched.back();
      touched.pop_back();
      mark[i] = 0;
      int oldNeed = g.need[i];
      g.need[i] = demand(i, l, g.need); // tentatively, for the operands below it
      long c = costOf(i, l, g.need[i]);
      change += c - g.cost[i];
      updates.push_back({i, oldNeed, c});
      const Op& op = m_.ops[i];
      if (op.kind == OpKind::Shift && op.a.valid() && !mark[op.a.index]) {
        mark[op.a.index] = 1;
        touched.push_back(op.a.index);
        std::push_heap(touched.begin(), touched.end());
      }
    }
    if (change < 0) {
      for (const Update& u : updates)
        g.cost[u.op] = u.cost;
      g.total += change;
      return true;
    }
    for (const Update& u : updates)
      g.need[u.op] = u.oldNeed;
    for (uint32_t x : group)
      l[x] -= delta;
    return false;
  }

  std::vector<int> descend(std::vector<int> l) const {
    Ledger g = ledger(l);
    std::vector<char> mark(n_, 0), in(n_, 0);
    std::vector<uint32_t> touched, group, work;
    std::vector<Update> updates;
    for (int sweep = 0; sweep < (quick_ ? 0 : 200); ++sweep) {
      bool improved = false;
      for (uint32_t i = 0; i < n_; ++i)
        for (int delta : {+1, -1}) {
          if (!movable(i, l)) continue;
          if (!closure(i, delta, l, in, group, work)) continue;
          improved |= tryMove(group, delta, l, g, mark, touched, updates);
        }
      if (!improved) break;
    }
    SHIFTLAW_ASSERT(g.total == bits(l), "the schedule's ledger drifted from its bit count");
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
