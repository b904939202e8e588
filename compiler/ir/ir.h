// The dataflow IR: a typed SSA graph of fixed-point ops in one vector (Cranelift style).
//
// Ops are stored in topological order and refer to their operands by dense ValueId (the index
// of the defining op). Analyses live in side tables indexed by ValueId, never on the ops.
// Passes rebuild a module through a Builder, which hash-conses ops, so common subexpressions
// (a product shared by several terms or outputs) exist once. A multiply's binding (the DSP step
// and unit schedule-dsp gives it, the ports split-wide-products cuts it for) and an op's
// hardware flags (how the Verilog builds it: OpFlags) are decisions the backend prints, not
// analyses, so they live on the op and in the IR text.
#pragma once

#include "compiler/law/law.h"

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace shiftlaw::ir {

enum class OpKind : uint8_t {
#define SHIFTLAW_OP(e, m, n, s) e,
#include "compiler/ir/ops.def"
#undef SHIFTLAW_OP
};

struct OpInfo {
  const char* mnemonic;
  int numOperands;
  const char* summary;
};
const OpInfo& opInfo(OpKind k);

/// A dense value number; equal to the index of the op that defines it.
struct ValueId {
  uint32_t index = UINT32_MAX;
  bool valid() const { return index != UINT32_MAX; }
  bool operator==(const ValueId&) const = default;
};

/// fix<width, frac>; width 0 means "not inferred yet".
struct FixType {
  int width = 0;
  int frac = 0;
  bool operator==(const FixType&) const = default;
};

/// Where a multiply runs. Set only on muls, only by schedule-dsp and split-wide-products.
struct MulBinding {
  int step = 0;             ///< shared schedule: the multiply step (1..steps); 0: not scheduled
  int unit = -1;            ///< shared schedule: the DSP (0..units-1)
  int portA = 0, portB = 0; ///< split onto portA x portB DSPs (0: the product is one DSP)
  bool operator==(const MulBinding&) const = default;
};

/// How the backend builds an op where more than one circuit computes its number: decisions
/// of the passes after the schedule (docs/passes.md), printed in the op's braces and checked
/// by the verifier. No flag changes a value, so the interpreters, the C model, the tape and
/// the analyses ignore them.
struct OpFlags {
  /// add, sub (fuse-csigns): its csign operand (a sub's b; an add's b, else its a) is steered
  /// into its own adder by the select's sign bit, x +- (t ^ s) + s: no negation in front.
  bool fusedCSign = false;
  /// csign, const (fuse-csigns): no signal of its own. A csign's every reader takes it into
  /// its adder; a constant's every reader is such a csign, so it is a literal in those adders.
  bool inAdders = false;
  /// sat (early-compares): its two compares run a stage early, on what its operand (an
  /// offset trunc) rounds, as flag registers beside that operand's register; the sat itself
  /// is a mux of the flags.
  bool earlyCompares = false;
  /// sat with earlyCompares: each compare whose bound fits the compared operand's width is two
  /// half-width compares side by side (their carry chains half as long).
  bool splitCompares = false;
  /// input (saturate-on-load): no register of its own; its one reader, a sat, is its
  /// register, loading the port saturated (the compares logic on the port's bits).
  bool saturatedOnLoad = false;
  /// mul (order-mul-operands): the Verilog writes operand b first, a sum: yosys's
  /// xilinx_dsp keeps equal-width operands in order, and only the first (the DSP48's A)
  /// reaches the pre-adder.
  bool bFirst = false;
  bool any() const { return *this != OpFlags{}; }
  bool operator==(const OpFlags&) const = default;
};

/// Each flag and its word in the IR text ("{fused-csign}"), in the order they print.
const std::vector<std::pair<bool OpFlags::*, const char*>>& flagWords();

struct Op {
  OpKind kind;
  ValueId a, b;
  int64_t imm0 = 0, imm1 = 0;
  FixType type;
  std::string name; ///< a readable name derived from the law ("x2_y", "u_acc"); may be empty
  MulBinding binding = {};
  OpFlags flags = {};
};

/// A read-only table (a ROM) that lookup ops read. Its index is the lookup operand's value at
/// `indexFrac` fraction bits (an integer: the operand is no finer), and entry k answers every
/// index whose low `addrBits` bits are k, so an index spanning at most 2^addrBits consecutive
/// integers needs no offset adder in front of the memory. Both definitions are by value, so
/// passes that move an operand's binary point keep them.
struct RomTable {
  std::string name;
  int addrBits = 1;
  int indexFrac = 0;
  std::vector<int64_t> values; ///< exactly 2^addrBits entries
  bool operator==(const RomTable&) const = default;
};

/// An approx op's bound is imm1 units of 2^-(frac + kApproxGuardBits) of its result.
inline constexpr int kApproxGuardBits = 24;

struct Port {
  std::string name;
  FixFormat format;
  double lo = 0, hi = 0; ///< the declared range, for reports
  mpq_class qlo, qhi;    ///< the declared range (exact)
};

/// Where a module is in the pipeline; the verifier checks the invariants of each stage.
struct ModuleStage {
  bool constMulsLowered = false;
  bool widthsInferred = false;
  bool pipelined = false;
  bool dspShared = false;     ///< schedule-dsp ran: muls share DSPs by step (II > 1)
  bool productsSplit = false; ///< split-wide-products ran: wide muls carry their DSP ports
};

struct Module {
  std::string top;
  std::vector<Op> ops;
  std::vector<Port> inputs, outputs;
  std::vector<RomTable> tables; ///< read by lookup ops (imm0)
  ModuleStage stage;

  const Op& op(ValueId v) const { return ops[v.index]; }
  size_t size() const { return ops.size(); }
  /// The value driving each output port, in port order.
  std::vector<ValueId> outputValues() const;
  /// A DSP-shared module's multiply steps and DSP units (0 when not shared).
  int dspSteps() const;
  int dspUnits() const;
};

/// Whether an op of module m holds its value in a register when m is pipelined (the pipeline
/// pass, the Verilog backend and the reports agree through this one rule). An input's
/// saturation is not one: the input's register saturates as it loads. Where saturate-on-load
/// made that explicit (OpFlags::saturatedOnLoad), the register is the sat's, not the input's.
bool producesRegister(const Module& m, const Op& op);
/// The bits of value v's signal in the Verilog: its type's, except a product's, written at its
/// natural width wa + wb (explicitly extended multiplier operands trip yosys's DSP matchers).
int signalWidth(const Module& m, ValueId v);
/// Whether v is what a DSP48's pre-adder can take: a two-input add, or one through a register.
bool isSum(const Module& m, ValueId v);
/// The csign operand an add or sub with OpFlags::fusedCSign steers into its adder: a sub's b;
/// an add's b when b is a csign, else its a.
ValueId fusedCSignOperand(const Module& m, const Op& op);
/// An early compare (OpFlags::earlyCompares) runs on the operand of the sat's rounding, with the
/// bounds moved through it: floor((x + c) / 2^d) > hi iff x > (hi + 1) 2^d - c - 1, and < lo iff
/// x < lo 2^d - c. The moved bounds, where `sat` can compare early (its operand an offset trunc,
/// d in [0, 40], the moved bounds within 2^62).
struct EarlyBounds {
  int64_t above, below; ///< x > above: the sat gives hi; x < below: lo
};
std::optional<EarlyBounds> earlyCompareBounds(const Module& m, const Op& sat);
/// The longest block-RAM delay line (a reg with imm0 cycles): one iCE40 EBR's 256 words.
constexpr int64_t kMaxDelayLineCycles = 256;

/// Appends ops to a module, reusing an identical existing op (same kind, operands and
/// immediates) instead of creating a second one.
class Builder {
public:
  explicit Builder(Module& m);
  ValueId create(Op op);

  ValueId input(int port, FixType t, std::string name);
  ValueId constant(int64_t v, int frac, std::string name = {});
  ValueId add(ValueId a, ValueId b, std::string name = {});
  ValueId sub(ValueId a, ValueId b, std::string name = {});
  ValueId neg(ValueId a, std::string name = {});
  /// a if select >= 0, else -a.
  ValueId csign(ValueId a, ValueId select, std::string name = {});
  ValueId mul(ValueId a, ValueId b, std::string name = {});
  ValueId cmul(ValueId a, int64_t mantissa, int exponent, std::string name = {});
  ValueId shift(ValueId a, int k, std::string name = {});
  ValueId trunc(ValueId a, int frac, int64_t offset = 0, std::string name = {});
  ValueId sat(ValueId a, int64_t lo, int64_t hi, int width, std::string name = {});
  ValueId reg(ValueId a, std::string name = {});
  ValueId lookup(ValueId index, int table, int frac, std::string name = {});
  ValueId lowBits(ValueId a, int bits, int frac, std::string name = {});
  ValueId approx(ValueId argument, ValueId value, int function, int64_t boundUnits,
                 std::string name = {});
  void output(int port, ValueId a);

  Module& module() { return m_; }
  const Op& op(ValueId v) const { return m_.ops[v.index]; }

private:
  struct Key {
    OpKind kind;
    uint32_t a, b;
    int64_t imm0, imm1;
    int frac, width;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  Module& m_;
  std::unordered_map<Key, ValueId, KeyHash> existing_;
};

/// The result frac of an op from its operands' (the frac half of the width rules).
int resultFrac(const Module& m, const Op& op);

/// Text form, e.g. "%3 = mul %1, %2 : fix<20,16>  // x_y", with the ports and stage flags
/// first. parseModule(print(m)) rebuilds m exactly, so print(parseModule(t)) == t for printed t.
std::string print(const Module& m);

/// Parses the text form. Throws UserError (file:line:col) on malformed text; the result still
/// has to pass verify() to be a valid module.
Module parseModule(const std::string& text, const std::string& fileName = "<ir>");

/// Checks every invariant listed in verifier.cpp; throws InternalError naming the first broken
/// one and the pass that broke it.
void verify(const Module& m, const std::string& afterPass);

/// Number of uses of each value.
std::vector<uint32_t> useCounts(const Module& m);

} // namespace shiftlaw::ir
