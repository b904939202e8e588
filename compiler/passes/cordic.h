// The shift-add CORDIC that sin and cos of one argument share: build-dataflow's alternative to
// a table, for when block RAM and DSPs are scarce. No multiplier and no memory: each step is
// three additions whose direction the angle's sign picks.
//
// Rotation mode, with theta at `argFrac` bits. The angle z is exact integer arithmetic at
// `angleFrac` bits; x and y carry `workFrac` bits:
//   start     (x, y, z) = (G, 0, theta),  G = round(2^workFrac / K),  K = prod sqrt(1 + 4^-i)
//   m quarter turns, d = sign(z) (+1 at 0):  (x, y) <- (-d y, d x),  z <- z - d Q
//   n steps, i = 0..n-1:  x <- x - d floor(y / 2^i),  y <- y + d floor(x / 2^i),  z <- z - d A_i
//   cos theta ~ x, sin theta ~ y, each rounded half up to `outFrac` bits
// with Q = round(pi/2 2^angleFrac), A_i = round(atan(2^-i) 2^angleFrac).
//
// The bound, for every theta in [lo, hi] (docs/fixed-point.md derives it):
//   |z| after the last step <= A_{n-1}: each constant c_k is at most the sum of those after it
//     plus the last, which planCordic checks on the integers, and |theta| <= sum c + A_{n-1};
//   the rotation done is theta - z + sum d (exact - rounded constant), so its angle is off by at
//     most A_{n-1} + sum |A_i - atan 2^-i| + m |Q - pi/2|      (in radians);
//   the floors add an error vector shorter than sqrt 2 2^-workFrac per step i >= 1, which the
//     later steps stretch by at most prod sqrt(1 + 4^-j);
//   the start vector's length is G K 2^-workFrac, not 1;
//   and the output rounding adds 1/2 ulp.
// Every term is computed in MPFR rounded upward.
#pragma once

#include <cstdint>
#include <vector>

namespace shiftlaw::passes {

struct CordicPlan {
  int quarterTurns = 0;        ///< m
  int workFrac = 0;            ///< x and y
  int angleFrac = 0;           ///< z
  int64_t gain = 0;            ///< G
  int64_t quarter = 0;         ///< Q
  std::vector<int64_t> angles; ///< A_0 .. A_{n-1}: n steps
  double bound = 0;            ///< on |cos - x_out| and |sin - y_out|, rounded up
};

/// The steps, precisions and constants for theta codes in [lo, hi] at argFrac, results at
/// outFrac: about outFrac + 2 steps, for a bound of about 1.5 ulp.
CordicPlan planCordic(int64_t lo, int64_t hi, int argFrac, int outFrac);

} // namespace shiftlaw::passes
