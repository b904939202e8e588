// Every compiler pass, one per file, each IR -> IR (or an analysis filling a side table).
// See docs/passes.md for what each guarantees.
#pragma once

#include "compiler/passes/factor.h"

#include "compiler/ir/ir.h"
#include "compiler/law/implement.h"

#include <string>
#include <vector>

namespace shiftlaw::passes {

/// build-dataflow: L_impl -> IR. Each input is saturated to its range; stages and products are
/// rounded (trunc, floor) to `internalFrac` fraction bits; every monomial is computed once and
/// shared; each term is cmul(product, coefficient); terms are summed; each output is rounded
/// to its format and saturated to its range.
struct BuildOptions {
  std::string top;
  std::vector<FixFormat> inputFormats, outputFormats;
  int internalFrac = 16;
  /// products: every term from shared products; horner: multivariate Horner factoring (each
  /// step a DSP-shaped (A+B)*C+D); auto: whichever needs fewer multiplies (then less depth).
  enum class Factoring { Auto, Products, Horner } factoring = Factoring::Auto;
  /// Round each Horner step's inner polynomial Q to internalFrac before v * Q. Off for targets
  /// with a pre-adder: a floor between the last add and the multiply would keep the add out of
  /// the DSP, and the wider operand costs nothing there.
  bool roundMulOperands = true;
  /// Work (factor trees, option combinations, DAG checks) the exhaustive tiling search may do
  /// before the greedy forms are used instead: a few milliseconds at most.
  long exactBudget = 30'000;
  /// A function table's segments fit 2^maxTableAddrBits entries (1024: four iCE40 EBRs at
  /// 1024 x 4 hold a value table of up to 16 bits); fewer widen the segments.
  int maxTableAddrBits = 10;
  /// sin and cos as tables, as the shift-add CORDIC (cordic.h: no DSP, no block RAM; tanh stays
  /// a table), or auto: tables while they fit `blockRams` iCE40-sized 4-Kbit blocks, and a
  /// CORDIC for each sin/cos whose table would not.
  enum class Functions { Auto, Table, Cordic } functions = Functions::Auto;
  int blockRams = -1; ///< the part's (-1: no limit)
  /// The tiling, when already planned (the precision search builds the same law many times).
  std::shared_ptr<const FactoringPlan> plan;
};
ir::Module buildDataflow(const Law& implemented, const BuildOptions& options);

/// The tiling build-dataflow uses: the exhaustive optimum (factor_exact.h) when the search
/// finishes within the budget and beats the greedy forms, else the greedy Horner or flat
/// products, whichever needs fewer multiplies (then less multiply depth).
FactoringPlan planFactoring(const Law& implemented, BuildOptions::Factoring factoring,
                            long exactBudget);

/// lower-const-mul: cmul(a, c) -> sum of +-shift(a, e) over the CSD digits of c.
/// Guarantees: no CMul remains; bit-exact (every step is exact).
ir::Module lowerConstMul(const ir::Module& m);

/// balance-sums: every maximal tree of add/sub/neg becomes a balanced tree of 2-input add/sub
/// over its signed leaves (depth ceil(log2 n)), negations folded into subtractions.
/// Guarantees: bit-exact; at most one neg per tree (only when every leaf is negative).
/// preAddIntoMul: a mixed-sign tree feeding a multiply ends in an add when it has two positive
/// leaves, so a "+"-only pre-adder (DSP48E1 in yosys 0.23) can take it.
ir::Module balanceSums(const ir::Module& m, bool preAddIntoMul = false);

/// narrow-mul-operands: floors multiplier operands so they fit widthA x widthB signed DSP ports
/// (the orientation dropping fewer bits); counts the narrowed operands in *narrowed.
ir::Module narrowMulOperands(const ir::Module& m, int widthA, int widthB, int* narrowed = nullptr);

/// The multiplies whose operand a "+"-only pre-adder of `preAdderWidth` bits takes (yosys
/// 0.23's DSP48E1 packing): a single-use 2-input add, directly or through one register.
int countPreAdders(const ir::Module& m, int preAdderWidth);

/// dce: removes ops no output depends on (inputs stay: they are ports).
ir::Module dce(const ir::Module& m);

/// Sound integer ranges of every value, for all inputs in range (__int128 endpoints).
struct IntRange {
  __int128 lo, hi;
};
std::vector<IntRange> rangeAnalysis(const ir::Module& m);

/// infer-widths: sets each width to the fewest bits holding its range. Throws UserError when
/// a value would need more than 64 bits.
ir::Module inferWidths(const ir::Module& m);

/// Real-valued error analysis (outward-rounded doubles): for each value, the interval of its
/// exact L_impl value and of (fixed - exact).
struct RealInterval {
  double lo, hi;
};
struct ErrorInfo {
  std::vector<RealInterval> exact, error;
  std::vector<double> outputBound; ///< max |error| at each output
};
/// With `box` (one interval per law input): only the input vectors whose values, once
/// saturated to their ranges, lie in the box.
ErrorInfo errorAnalysis(const ir::Module& m, const std::vector<RealInterval>* box = nullptr);

/// The error bound of each output by subdivision: branch and bound, halving the sub-box with
/// the largest bound across its widest input, the largest bound over the sub-boxes kept.
/// Sound (every saturated input lies in some sub-box) and tighter, as each sub-box's ranges
/// are narrower: the products X(a) E(b) see less of what a could be, and boxes where the output
/// saturates prove only the gap. At most `maxBoxes` analyses.
struct BoundBox {
  std::vector<RealInterval> ranges; ///< one per law input (inputs the law ignores: unbounded)
  std::vector<double> bound;        ///< each output's bound over this sub-box
};
/// On a module of more than 128 ops the analyses are fewer (by the square of the size, at
/// least 32), so large laws compile in a fraction of a second: subdivisionAnalyses says how
/// many.
int subdivisionAnalyses(const ir::Module& m, int maxBoxes = 512);
/// `worst`: the sub-boxes with the largest bounds, largest first (at most `keep`), where a
/// search for the worst input should look.
std::vector<double> subdividedBound(const ir::Module& m, int maxBoxes = 512,
                                    std::vector<BoundBox>* worst = nullptr, size_t keep = 8);

/// center-rounding: picks the offset of each output's final trunc so that the accumulated
/// one-sided floor errors are centred on zero (halving the bound at the cost of one constant).
ir::Module centerRounding(const ir::Module& m);

/// allocate-precision: each plain internal trunc's fraction chosen on its own (see
/// allocate_precision.cpp) so the datapath needs the fewest bits while every output's
/// subdividedBound stays within its target. Products wider than portA x portB (0: no split)
/// are counted by their partial products.
struct AllocationInfo {
  long bitsBefore = 0, bitsAfter = 0; ///< the datapath-bit measure at G, and as allocated
  int roundings = 0;                  ///< the rounding points whose fractions were free
  bool workBudgetReached = false;     ///< a descent stopped at its work budget (large laws)
};
ir::Module allocatePrecision(const ir::Module& m, const std::vector<double>& targets, int portA,
                             int portB, AllocationInfo* info = nullptr);

/// pipeline: full pipelining at II = 1. Each mul, add, sub, neg, sat and offset trunc gets a
/// register after it (ir::producesRegister); operands arriving early are delayed by shared
/// register chains.
struct PipelineInfo {
  int latency = 0;
  /// Delay-register bits of the schedule, and of the as-soon-as-possible one it improves on.
  long delayBits = 0, asapDelayBits = 0;
};
ir::Module pipeline(const ir::Module& m, PipelineInfo& info);

/// delay-lines: each stretch of >= 3 chained regs without a reader in between, at least 40 bits
/// of flip-flops, becomes one reg of imm0 cycles (a block-RAM ring buffer in the Verilog), the
/// most flip-flops per block first, within the part's `blockRams` 4-Kbit blocks less those its
/// function tables take. `used`: the blocks taken.
ir::Module delayLines(const ir::Module& m, int blockRams, int* used = nullptr);
/// The 4-Kbit blocks (256 x 16) one delay line of `width` bits takes.
int delayLineBlocks(int width);

/// schedule-dsp: the multiplies on at most `budget` shared DSPs, time-multiplexed: each mul's
/// binding gets its step and DSP (see schedule_dsp.cpp); latency = II = steps + 2.
ir::Module scheduleDsp(const ir::Module& m, int budget);

/// split-wide-products: binds every multiply wider than portA x portB DSP ports to those ports,
/// so the backend writes it as port-sized partial products (compiler/targets/mul_split.h).
ir::Module splitWideProducts(const ir::Module& m, int portA, int portB);

// The rows after the schedule decide how the Verilog builds what the final module computes,
// each as an ir::OpFlags flag on the ops it applies to (docs/passes.md); none changes a value.

/// saturate-on-load: an input read only by its sat has no register; the sat registers the port
/// saturated (OpFlags::saturatedOnLoad). Pipelined modules only.
ir::Module saturateOnLoad(const ir::Module& m);

/// early-compares: a sat of an offset trunc compares on the trunc's operand a stage early
/// (OpFlags::earlyCompares), in halves where that operand is wider than `splitAbove` bits
/// (OpFlags::splitCompares). Pipelined modules only.
ir::Module earlyCompares(const ir::Module& m, int splitAbove);

/// fuse-csigns: an add or sub of a csign steers it into its own adder (OpFlags::fusedCSign); a
/// csign every reader fuses, and a constant only such csigns read, have no signal of their own
/// (OpFlags::inAdders).
ir::Module fuseCSigns(const ir::Module& m);

/// order-mul-operands: a multiply whose b is a sum and a is not names b first
/// (OpFlags::bFirst), the DSP48's A port, which alone reaches the pre-adder.
ir::Module orderMulOperands(const ir::Module& m);

/// The DSP multiplies op `mulIndex` (a mul) takes: 1, or its partial products when split.
int dspMultipliesOf(const ir::Module& m, uint32_t mulIndex);

} // namespace shiftlaw::passes
