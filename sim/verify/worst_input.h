// The targeted search for the input with the largest error, |fixed(xq) - clip(L_impl(xq))|,
// behind verify's "worst found": random vectors alone rarely meet the inputs where a design's
// floors line up. Multi-start coordinate ascent over the input grid: from the worst vectors
// seen so far, each input in turn is moved to the best code in a window around it and at steps
// of every power of two, until no move improves or the budget is spent. The error is the
// tape interpreter's output against the exact reference (verify checks RTL == tape).
#pragma once

#include "runtime/tape.h"
#include "sim/verify/exact_reference.h"

#include <cstdint>
#include <vector>

namespace shiftlaw::sim {

struct WorstInput {
  std::vector<int64_t> input; ///< the witness: an input vector (port integers)
  size_t output = 0;          ///< the output where its error is
  double error = 0;
  uint64_t evaluations = 0;
};

/// The worst input found from `starts` (each a vector of the tape's inputs) within `budget`
/// evaluations of the error; deterministic for the same arguments.
WorstInput searchWorstInput(const runtime::Tape& tape, const ExactReference& exact,
                            const std::vector<std::vector<int64_t>>& starts, uint64_t budget);

/// The largest error over the outputs at input x, and which output it is.
double inputError(const runtime::Tape& tape, const ExactReference& exact, const int64_t* x,
                  size_t* output = nullptr);

} // namespace shiftlaw::sim
