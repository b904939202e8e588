// The bit-exact fixed-point model of a compiled law, as a flat instruction tape.
//
// The compiler emits a Tape from its final IR; this runtime executes it with no dependency on
// the compiler. It is the "fixed" reference that verify checks RTL and C against, and the
// controller that eval --mode fixed runs in closed loop. Every slot holds an integer whose
// range the compiler proved to fit 64 bits, so the arithmetic below cannot overflow.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shiftlaw::runtime {

enum class TapeOp : uint8_t {
  Input, ///< slot = in[imm0]
  Const, ///< slot = imm0
  Add,   ///< slot = (a << sa) + (b << sb)
  Sub,   ///< slot = (a << sa) - (b << sb)
  Neg,   ///< slot = -a
  Mul,   ///< slot = a * b
  Trunc, ///< imm0 > 0: slot = floor((a + imm1) / 2^imm0); imm0 < 0: slot = a << -imm0
  Sat,   ///< slot = clamp(a, imm0, imm1)
  // Fused forms, emitted by the compiler to save dispatches:
  MulShr,   ///< slot = floor(a * b / 2^imm0)
  AddImm,   ///< slot = (a << sa) + imm0
  RSubImm,  ///< slot = imm0 - (a << sa)
  InputSat, ///< slot = clamp(in[b], imm0, imm1)
  // Function tables (sin, cos, tanh):
  Lookup,  ///< slot = tables[imm0][(a << sa) & imm1]  (imm1 = the table's size - 1)
  LowBits, ///< slot = (a << sa) & imm0                 (imm0 = 2^k - 1)
  // CORDIC (sin, cos):
  CSign ///< slot = b < 0 ? -a : a
};

struct TapeInstr {
  TapeOp op;
  uint8_t sa = 0, sb = 0;
  uint32_t dst = 0, a = 0, b = 0;
  int64_t imm0 = 0, imm1 = 0;
};

struct PortFormat {
  std::string name;
  int width = 0, frac = 0;
  double lo = 0, hi = 0;    ///< declared range
  int64_t qlo = 0, qhi = 0; ///< representable range, as integers
};

struct Tape {
  std::vector<PortFormat> inputs, outputs;
  std::vector<TapeInstr> code;
  std::vector<std::vector<int64_t>> tables; ///< read by lookup; each 2^k entries
  std::vector<uint32_t> outputSlots;
  uint32_t numSlots = 0;

  /// Evaluates one input vector; `scratch` must hold numSlots values.
  void run(const int64_t* in, int64_t* out, int64_t* scratch) const;
};

/// Serialises a tape to JSON text and back (DIR/model.json); load throws std::runtime_error
/// with a description on malformed input.
std::string tapeToJson(const Tape& tape);
Tape tapeFromJson(const std::string& text);

} // namespace shiftlaw::runtime
