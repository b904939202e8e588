// The table a function is implemented by: build-dataflow's helper for sin, cos and tanh.
//
// An argument code x (an integer at `argFrac` fraction bits) splits into a segment i = floor(x /
// 2^s) and an offset t = x mod 2^s. Two tables indexed by i hold the function at the segment's
// start and the step to the next one, both rounded to `outFrac` bits:
//   V[i] = round(f(i 2^s 2^-argFrac) 2^outFrac),   D[i] = V[i+1] - V[i],
//   F(x) = V[i] + floor((D[i] t + 2^(s-1)) / 2^s)          (s = 0: F(x) = V[x], no multiply)
// |F(x) - f(x)| <= max|f''| h^2 / 8 (linear interpolation over h = 2^(s - argFrac); in turns
//                                    f(2 pi x) has (2 pi)^2 max|f''|)
//               + 1/2 ulp (V rounded; interpolating rounded values keeps that)
//               + 1/2 ulp (the product rounded half up)        (s = 0: 1/2 ulp in all)
// The segment width is the widest keeping the interpolation within half an ulp, widened until
// the segments fit 2^maxAddrBits entries. Entries sit at the segment's low address bits.
#pragma once

#include "compiler/law/functions.h"

#include <cstdint>
#include <vector>

namespace shiftlaw::passes {

struct FunctionTablePlan {
  int segmentBits = 0; ///< s
  int addrBits = 1;
  int64_t segments = 0;              ///< how many segments the argument's codes span
  std::vector<int64_t> value, slope; ///< 2^addrBits entries each (slope empty when s = 0)
  double interpolationBound = 0;     ///< max|f''| h^2 / 8
  double bound = 0;                  ///< sound, for every code in [lo, hi], rounded up
};

/// 4-Kbit block RAMs (iCE40 SB_RAM40_4K: 256 x 16, 512 x 8, 1024 x 4, 2048 x 2) a depth x width
/// ROM takes; 0 when yosys makes it logic instead, as yosys 0.23's memory_libmap does when the
/// ROM's bits at 1/16 each cost no more than the blocks at 64 each (measured: 128 x 8 is logic,
/// 128 x 9 one EBR, 64 x 17 logic).
int romBlocks4K(size_t depth, int width);

/// What a table's index counts: radians, or turns (the index x stands for 2 pi x radians; sin
/// and cos of a range-reduced argument, whose table then spans at most a quarter turn).
enum class TableArgument { Radians, Turns };

FunctionTablePlan planFunctionTable(MathFunction f, int64_t lo, int64_t hi, int argFrac,
                                    int outFrac, int maxAddrBits,
                                    TableArgument unit = TableArgument::Radians);

} // namespace shiftlaw::passes
