// report.json (DESIGN 1.3) and law_impl.json (the exact implemented law that verify checks
// the hardware against).
#pragma once

#include "compiler/driver/compile.h"
#include "compiler/law/implement.h"
#include "compiler/passes/factor.h"
#include "runtime/law_impl.h"

#include <nlohmann/json.hpp>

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
  bool perNodePrecision = false;                      ///< allocate-precision ran
  passes::AllocationInfo allocation;                  ///< its datapath bits at G and as allocated
  long delayBits = 0, asapDelayBits = 0;              ///< pipeline: delay-register bits, and ASAP's
  const std::vector<passes::BoundBox>* worstBoxes = nullptr; ///< the bound's largest sub-boxes
};

/// report.json's document (written with dump(2)).
nlohmann::ordered_json reportJson(const ReportInputs& r);

/// Every output of L_impl and of L as written, expanded over the raw inputs, exact
/// (law_impl.json, runtime/law_impl.h).
runtime::ExpandedLaw expandedLaw(const Law& requested, const Law& implemented);

} // namespace shiftlaw
