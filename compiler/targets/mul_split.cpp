#include "compiler/targets/mul_split.h"

namespace shiftlaw {

std::vector<MulPiece> operandPieces(int width, int limit) {
  std::vector<MulPiece> pieces;
  int lo = 0;
  while (width - lo > limit) {
    pieces.push_back({lo, limit - 1, false});
    lo += limit - 1;
  }
  pieces.push_back({lo, width - lo, true});
  return pieces;
}

MulSplit planMulSplit(int wa, int wb, int portA, int portB) {
  MulSplit straight{false, operandPieces(wa, portA), operandPieces(wb, portB)};
  MulSplit swapped{true, operandPieces(wa, portB), operandPieces(wb, portA)};
  return swapped.products() < straight.products() ? swapped : straight;
}

} // namespace shiftlaw
