// report.json (DESIGN 1.3) and law_impl.json (the exact implemented law that verify checks
// the hardware against).
#pragma once

#include "compiler/driver/compile.h"
#include "compiler/law/implement.h"
#include "compiler/passes/factor.h"

namespace shiftlaw {

struct ReportInputs {
  std::string top;
  const ir::Module* module;
  const Law* law;
  const ImplementedLaw* impl;
  std::string coeffPolicy, target;
  double errorBound, coeffError;
  std::vector<double> coeffErrorPerOutput, errorBoundPerOutput;
  int latency, internalFrac, keepFrac;
  const std::vector<PassRecord>& passes;
  int narrowedOperands = 0;
  int initiationInterval = 1;
  int sharedDsps = -1; ///< with --dsp: the shared multipliers; -1: fully pipelined
  const passes::FactoringPlan* tiling = nullptr;
  int splitPortA = 0, splitPortB = 0; ///< > 0: wide products split onto these DSP ports
  const std::vector<std::string>* warnings = nullptr; ///< listed when there are any
};

std::string reportJson(const ReportInputs& r);

/// {"inputs": [{name, lo, hi}], "outputs": [{name, lo, hi}], "polynomials": [[{"exponents":
/// [...], "coefficient": "p/q"}]], "requested": ...}: every output of L_impl ("polynomials") and
/// of L as written ("requested") expanded over the raw inputs, exact.
std::string implementedLawJson(const Law& requested, const Law& implemented);

} // namespace shiftlaw
