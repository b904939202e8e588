// allocate-precision: fraction bits chosen per rounding point instead of one internal precision.
//
// Requires: center-rounding's form (each output sat(trunc(acc)) or sat(acc)). Guarantees: every
// output's proven bound (subdividedBound) stays within its target; only the fractions of plain
// internal truncs change (and the output offsets, re-centred); ops downstream take the formats
// their operands now have.
//
// One global precision G spends bits where they buy nothing: a floor whose error is multiplied
// by 1/8 before it reaches the output needs three bits fewer than one multiplied by 1, and a
// narrow sum needs a narrower register. Starting from G + kHeadroom everywhere (so bits can
// also move to where they matter), the pass repeatedly lowers by one bit the trunc that saves
// the most datapath bits per unit of bound it adds, while every bound stays within target. The
// saving is measured, not modelled: widths inferred and the pipeline scheduled on the candidate,
// counting adder bits, register bits (delays included) and DSPs (a split product's partials).
//
// Frozen: the output rounding (its format is the port's), and everything feeding a function's
// implementation (its table or CORDIC was built for those formats, and its bound relies on it).
#include "compiler/passes/passes.h"
#include "compiler/passes/pipeline_schedule.h"
#include "compiler/passes/rewrite.h"
#include "compiler/targets/mul_split.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shiftlaw::passes {

using namespace ir;

namespace {

constexpr int kHeadroom = 2; // bits above G a rounding may start from
constexpr int kLowestFrac = -24;
constexpr int kSubdivisionBoxes = 128; // a guide: the final check and the proof use more
constexpr long kBitsPerDsp = 64;       // a DSP saved is worth this many fabric bits
// Each descent may spend this much work, counted in ops analysed (a candidate costs its size
// times the analyses its bound runs, plus the passes that rebuild and schedule it, whose cost
// per op grows with the module): about a tenth of a second. The examples finish within it; on
// a law of hundreds of ops the descent stops early, with every step taken already proven
// within target. A count, not a clock, so the same law gives the same design on any machine.
constexpr double kWorkPerDescent = 12e6;
double passesPerCandidate(size_t ops) {
  return 24 * (1 + static_cast<double>(ops) / 128); // rebuild, centring, widths, schedule
}

/// A rounding point whose fraction is free: an internal trunc, or a floor placed on an operand
/// of an add, sub or mul (slot 0 or 1), which starts as nothing (above the operand's fraction).
struct Knob {
  uint32_t op;
  int slot;    ///< -1: the trunc op itself; 0, 1: a floor on operand a, b of op
  int highest; ///< the fraction it starts from
};

struct Candidate {
  std::vector<double> bound;
  long cost = 0;
};

class Allocator {
public:
  Allocator(const Module& m, const std::vector<double>& targets, int portA, int portB)
      : m_(m), targets_(targets), portA_(portA), portB_(portB) {}

  bool budgetReached() const { return budgetReached_; }

  Module run(AllocationInfo* info) {
    findKnobs();
    Module atG = centerRounding(m_);
    long costAtG = cost(atG, false);
    if (info) info->bitsBefore = info->bitsAfter = costAtG;
    if (knobs_.empty()) return atG;
    if (!affordable(1)) return atG; // not even the first descent: stay at G
    std::vector<int> fracs(knobs_.size());
    for (size_t k = 0; k < knobs_.size(); ++k)
      fracs[k] = knobs_[k].highest;
    // The inner loop judges candidates by the one-box analysis (fast, and never below the
    // subdivided bound); a second descent then spends what subdivision proves on top.
    if (Module start = retype(fracs, &fracs);
        !within(errorAnalysis(start).outputBound) || !roundsEveryOutput(start))
      return atG;
    descend(fracs, 1, [](const Module& c) { return errorAnalysis(c).outputBound; });
    descend(fracs, subdivisionAnalyses(m_, kSubdivisionBoxes),
            [](const Module& c) { return subdividedBound(c, kSubdivisionBoxes); });
    Module out = retype(fracs);
    if (!within(subdividedBound(out)) || !roundsEveryOutput(out) || cost(out, false) >= costAtG)
      return atG;
    if (info) {
      info->bitsAfter = cost(out, false);
      info->roundings = static_cast<int>(knobs_.size());
    }
    return out;
  }

private:
  // Lowers one rounding by one bit at a time: the one saving the most bits per unit of bound
  // it adds, while every output stays within target. Lazily: a score stays as last measured
  // until its rounding is the best candidate again (lowering one rounding rarely makes another
  // better), and all are measured afresh before giving up. `analyses`: how many error analyses
  // one call of boundOf runs (for the work budget).
  template <typename Bound> void descend(std::vector<int>& fracs, int analyses, Bound&& boundOf) {
    struct Step {
      double score = 0;
      long cost = 0;
      double used = 0;
    };
    Module base = retype(fracs);
    double used = worstRatio(boundOf(base));
    long current = cost(base, true);
    double work = 0;
    const double perCandidate = candidateWork(analyses);
    auto spent = [&] {
      budgetReached_ = budgetReached_ || work > kWorkPerDescent;
      return work > kWorkPerDescent;
    };
    if (!affordable(analyses)) return;
    auto measure = [&](size_t k) {
      Step s;
      if (fracs[k] <= kLowestFrac || spent()) return s;
      work += perCandidate;
      --fracs[k];
      Module c = retype(fracs);
      ++fracs[k];
      s.cost = cost(c, true);
      long saved = current - s.cost;
      if (saved <= 0) return s;
      if (!roundsEveryOutput(c)) return s;
      s.used = worstRatio(boundOf(c));
      if (s.used <= 1) s.score = static_cast<double>(saved) / std::max(s.used - used, 1e-12);
      return s;
    };
    std::vector<Step> steps(knobs_.size());
    auto refresh = [&] {
      for (size_t k = 0; k < knobs_.size(); ++k)
        steps[k] = measure(k);
    };
    refresh();
    bool fresh = true;
    for (;;) {
      size_t best = 0;
      for (size_t k = 1; k < steps.size(); ++k)
        if (steps[k].score > steps[best].score) best = k;
      if (steps[best].score <= 0 || spent()) {
        if (fresh || spent()) return;
        refresh();
        fresh = true;
        continue;
      }
      if (!fresh) {
        // Stale: measure again, and take it only if it still leads.
        double stale = steps[best].score;
        steps[best] = measure(best);
        if (steps[best].score < stale) {
          double next = 0;
          for (size_t k = 0; k < steps.size(); ++k)
            if (k != best) next = std::max(next, steps[k].score);
          if (steps[best].score < next || steps[best].score <= 0) continue;
        }
      }
      --fracs[best];
      retype(fracs, &fracs); // the knobs downstream of it may now start lower
      current = steps[best].cost;
      used = steps[best].used;
      steps[best] = measure(best);
      fresh = false;
    }
  }

  void findKnobs() {
    size_t n = m_.size();
    // Everything an approx's implementation reads, the argument included.
    std::vector<char> frozen(n, 0);
    for (uint32_t i = n; i-- > 0;) {
      const Op& op = m_.ops[i];
      if (op.kind == OpKind::Approx) frozen[op.b.index] = frozen[op.a.index] = 1;
      if (frozen[i])
        for (ValueId v : {op.a, op.b})
          if (v.valid()) frozen[v.index] = 1;
    }
    std::vector<char> roundsOutput(n, 0);
    for (const Op& op : m_.ops)
      if (op.kind == OpKind::Output) {
        roundsOutput[op.a.index] = 1;
        if (m_.op(op.a).kind == OpKind::Sat) roundsOutput[m_.op(op.a).a.index] = 1;
      }
    for (uint32_t i = 0; i < n; ++i) {
      const Op& op = m_.ops[i];
      if (frozen[i] || roundsOutput[i]) continue;
      if (op.kind == OpKind::Trunc && op.imm1 == 0) {
        // A trunc that narrows a multiplier operand to its port may not widen it.
        bool feedsMul = false;
        for (const Op& r : m_.ops)
          feedsMul |= r.kind == OpKind::Mul && (r.a.index == i || r.b.index == i);
        int frac = static_cast<int>(op.imm0);
        knobs_.push_back({i, -1, feedsMul ? frac : frac + kHeadroom});
      }
      bool arithmetic = op.kind == OpKind::Add || op.kind == OpKind::Sub || op.kind == OpKind::Mul;
      if (!arithmetic) continue;
      for (int slot = 0; slot < 2; ++slot) {
        ValueId v = slot == 0 ? op.a : op.b;
        const Op& operand = m_.op(v);
        // Constants are exact already; a trunc operand is a knob of its own.
        if (operand.kind == OpKind::Const || operand.kind == OpKind::Trunc) continue;
        // Nor, in a sum, a sum or a shifted rounding: the analysis gives the bits such a floor
        // drops symbols of their own, blind to the bits they are made of (the terms summed,
        // the rounded value's), so its bound is loose and the descent would spend the target
        // on error that is not there. Measured without these knobs: bound / worst found 1.33
        // -> 1.18 on thesis.pysindy and 1.31 -> 1.01 on a one-input law, for 6 % more datapath
        // bits on the thesis law and under 1 % on the student.
        bool sum = operand.kind == OpKind::Add || operand.kind == OpKind::Sub;
        bool shiftedRounding =
            operand.kind == OpKind::Shift && m_.op(operand.a).kind == OpKind::Trunc;
        if ((sum || shiftedRounding) && op.kind != OpKind::Mul) continue;
        if (slot == 1 && op.a == op.b) continue;
        knobs_.push_back({i, slot, kNoFloor});
      }
    }
  }

  // m_ with each knob at its fraction (a floor that would drop nothing is not there),
  // downstream formats re-derived, and the output roundings centred anew. `effective`, if
  // given, receives each knob's fraction as it took effect: at most its operand's, which the
  // knobs upstream set (a knob above it drops nothing, and lowering it by one would not either).
  Module retype(const std::vector<int>& fracs, std::vector<int>* effective = nullptr) const {
    constexpr int kNoKnob = -1;
    std::vector<int> truncKnob(m_.size(), kNoKnob), floorKnobA(m_.size(), kNoKnob),
        floorKnobB(m_.size(), kNoKnob);
    for (size_t k = 0; k < knobs_.size(); ++k) {
      const Knob& knob = knobs_[k];
      (knob.slot < 0    ? truncKnob
       : knob.slot == 0 ? floorKnobA
                        : floorKnobB)[knob.op] = static_cast<int>(k);
    }
    std::vector<int> took = fracs;
    uint32_t index = 0;
    Module out = rebuild(m_, [&](Builder& b, Op op) -> ValueId {
      uint32_t i = index++;
      // Whether knob k drops bits of v (not if v has no more than its fraction already).
      auto drops = [&](ValueId v, int k) {
        int have = b.op(v).type.frac;
        took[k] = std::min(fracs[k], have);
        return fracs[k] < have;
      };
      auto round = [&](ValueId v, int k) {
        return k != kNoKnob && drops(v, k) ? b.trunc(v, fracs[k]) : v;
      };
      if (int k = truncKnob[i]; op.kind == OpKind::Trunc && k != kNoKnob) {
        if (!drops(op.a, k)) return op.a;
        op.imm0 = fracs[k];
      }
      if (floorKnobA[i] != kNoKnob || floorKnobB[i] != kNoKnob) {
        bool square = op.a == op.b;
        op.a = round(op.a, floorKnobA[i]);
        op.b = square ? op.a : round(op.b, floorKnobB[i]);
      }
      return keep(b, op);
    });
    if (effective) *effective = std::move(took);
    return centerRounding(dce(out));
  }
  static constexpr int kNoFloor = 1 << 16; // a floor knob's start: above any operand's fraction

  double candidateWork(int analyses) const {
    return static_cast<double>(m_.size()) * (passesPerCandidate(m_.size()) + analyses);
  }
  // A descent that cannot score every rounding once could not choose among them: it is not
  // started (and the report says the budget was reached).
  bool affordable(int analyses) {
    bool fits = candidateWork(analyses) * static_cast<double>(knobs_.size()) <= kWorkPerDescent;
    budgetReached_ = budgetReached_ || !fits;
    return fits;
  }

  bool within(const std::vector<double>& bound) const { return worstRatio(bound) <= 1; }
  // Each output still rounds (its accumulator keeps more fraction bits than the port): that
  // rounding is a register, beside which the saturation compares are registered.
  static bool roundsEveryOutput(const Module& c) {
    for (const Op& op : c.ops) {
      if (op.kind != OpKind::Output || c.op(op.a).kind != OpKind::Sat) continue;
      const Op& round = c.op(c.op(op.a).a);
      if (round.kind == OpKind::Trunc && c.op(round.a).type.frac <= round.imm0) return false;
    }
    return true;
  }
  double worstRatio(const std::vector<double>& bound) const {
    double r = 0;
    for (size_t k = 0; k < targets_.size(); ++k)
      r = std::max(r, bound[k] / targets_[k]);
    return r;
  }

  // The datapath bits the design would cost: adders, registers (delay chains included) and
  // DSPs, after widths are inferred and the pipeline is scheduled (`quick`: estimated).
  long cost(const Module& candidate, bool quick) const {
    Module sized = inferWidths(candidate);
    long bits = schedulePipeline(sized, quick).delayBits;
    for (const Op& op : sized.ops) {
      if (op.kind == OpKind::Mul) {
        int wa = sized.op(op.a).type.width, wb = sized.op(op.b).type.width;
        int dsps = portA_ > 0 ? planMulSplit(wa, wb, portA_, portB_).products() : 1;
        bits += kBitsPerDsp * dsps;
        continue;
      }
      if (producesRegister(sized, op)) bits += op.type.width;
      if (op.kind == OpKind::Add || op.kind == OpKind::Sub || op.kind == OpKind::Neg)
        bits += op.type.width;
    }
    return bits;
  }

  const Module& m_;
  std::vector<double> targets_;
  int portA_, portB_;
  std::vector<Knob> knobs_;
  bool budgetReached_ = false;
};

} // namespace

Module allocatePrecision(const Module& m, const std::vector<double>& targets, int portA, int portB,
                         AllocationInfo* info) {
  Allocator allocator(m, targets, portA, portB);
  Module out = allocator.run(info);
  if (info) info->workBudgetReached = allocator.budgetReached();
  return out;
}

} // namespace shiftlaw::passes
