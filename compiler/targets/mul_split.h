// Splitting a product wider than the DSP ports into port-sized partial products.
//
// An operand of w bits is cut into pieces from the bottom: every piece but the top one is
// `limit - 1` bits, unsigned (so it fits the signed port with a 0 on top); the top piece is
// signed. Then a * b = sum over piece pairs of (a_i * b_j) << (lo_i + lo_j), exactly: one DSP
// per pair. The orientation (which operand takes port A) is the one with fewer pairs.
#pragma once

#include <vector>

namespace shiftlaw {

struct MulPiece {
  int lo;     ///< lowest bit of the operand this piece holds
  int width;  ///< its bits
  bool isTop; ///< signed (the operand's top); the others are unsigned
};

struct MulSplit {
  bool swapped = false; ///< operand a goes to port B
  std::vector<MulPiece> a, b;
  int products() const { return static_cast<int>(a.size() * b.size()); }
};

/// The pieces of a signed `width`-bit operand for a signed `limit`-bit port.
std::vector<MulPiece> operandPieces(int width, int limit);
/// How a wa x wb signed product maps onto portA x portB DSPs (one pair when it fits).
MulSplit planMulSplit(int wa, int wb, int portA, int portB);

} // namespace shiftlaw
