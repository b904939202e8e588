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
#include <map>
#include <vector>

namespace shiftlaw::passes {

/// What range() may know of the symbols: which are bits of one value, and which patterns that
/// value's low bits can take. A square's can take few (44 of the 256 patterns mod 2^8; mod 8
/// only 0, 1 and 4): a floor dropping bits 0..2 of v^2 errs by at most 4 ulp, not 7, and two
/// floors of shifts of v^2 sharing those bits err together only as a square's bits allow.
struct SymbolBits {
  static constexpr int kPatternBits = 8;
  struct Bit {
    uint32_t value;
    int bit;        ///< < 0: the symbol is no bit of a value
    bool patterned; ///< a bit below kPatternBits of a value in `patterns`
  };
  std::vector<Bit> of; ///< by symbol
  /// value -> the patterns its low kPatternBits bits can take
  std::map<uint32_t, const std::vector<uint32_t>*> patterns;
};

struct AffineError {
  struct Term {
    uint32_t symbol;
    RealInterval coeff;
  };
  std::vector<Term> terms; ///< by symbol, ascending
  RealInterval rest{0, 0};

  static AffineError constant(RealInterval r) { return {{}, r}; }
  /// The values the form can take with each symbol anywhere in [0, 1] (outward rounded), and
  /// the bits of a value in `bits.patterns` only in the patterns listed there.
  RealInterval range(const SymbolBits* bits = nullptr) const;
  /// Keeps the `most` terms of largest coefficient, the others joining the remainder (sound:
  /// g b lies in hull(g, 0)), so that forms stay short on laws of hundreds of floors.
  void truncateTo(size_t most);
};

AffineError operator+(const AffineError& a, const AffineError& b);
AffineError operator-(const AffineError& a);
/// Each coefficient and the remainder times x: sound when x encloses the factor's value.
AffineError operator*(const AffineError& a, RealInterval x);

} // namespace shiftlaw::passes
