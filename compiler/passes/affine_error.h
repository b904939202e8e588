// An error as an affine form over 0/1 symbols, which is how error-analysis sees that two
// floors of one value are correlated.
//
// E = sum_j g_j b_j + r, where each symbol b_j is a number in [0, 1] that every use shares (a
// bit of some value, or the dropped fraction of one floor), each coefficient g_j lies in an
// interval (a product's exact operand X(a) multiplies it), and r is an interval remainder.
// floor(v / 2^d) 2^d - v is minus the low d bits of v's integer: two floors of shifts of one
// value (x2 >> 2 and x2 >> 5, say) drop bits they share, and when those errors reach an output
// with opposite signs, their bits' coefficients cancel where two intervals could only add.
#pragma once

#include "compiler/passes/passes.h"

#include <cstdint>
#include <vector>

namespace shiftlaw::passes {

struct AffineError {
  struct Term {
    uint32_t symbol;
    RealInterval coeff;
  };
  std::vector<Term> terms; ///< by symbol, ascending
  RealInterval rest{0, 0};

  static AffineError constant(RealInterval r) { return {{}, r}; }
  /// The values the form can take with each symbol anywhere in [0, 1] (outward rounded).
  RealInterval range() const;
  /// Keeps the `most` terms of largest coefficient, the others joining the remainder (sound:
  /// g b lies in hull(g, 0)), so that forms stay short on laws of hundreds of floors.
  void truncateTo(size_t most);
};

AffineError operator+(const AffineError& a, const AffineError& b);
AffineError operator-(const AffineError& a);
/// Each coefficient and the remainder times x: sound when x encloses the factor's value.
AffineError operator*(const AffineError& a, RealInterval x);

} // namespace shiftlaw::passes
