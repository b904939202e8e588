// Emission: read-only views of a finished module (widths inferred; pipelined, or dsp-shared
// by schedule-dsp; wide products bound to their DSP ports by split-wide-products). The
// backend decides nothing about the hardware: it prints what the IR says.
//
// prepareNames() is the one step that decides names; every emitter reads its result, so the
// Verilog, the C model and the reports agree on what a signal is called.
#pragma once

#include "compiler/ir/ir.h"
#include "runtime/law_impl.h"
#include "runtime/tape.h"

#include <string>
#include <vector>

namespace shiftlaw::backend {

/// A unique, legal Verilog and C identifier for every value, derived from its op's name
/// ("x2_y", "u_acc"); ports keep the law's names.
std::vector<std::string> prepareNames(const ir::Module& m);

struct HeaderInfo {
  std::string source;                  ///< law file
  std::vector<std::string> statements; ///< the law as written
  double errorBound = 0, coeffError = 0;
  int latency = 0;
  std::string generator; ///< "shiftlaw 0.1.0"
};

std::string emitVerilog(const ir::Module& m, const std::vector<std::string>& names,
                        const HeaderInfo& header);
/// <top>.h and <top>.c: `void <top>_eval(const int64_t in[], int64_t out[])`.
std::string emitCHeader(const ir::Module& m, const HeaderInfo& header);
std::string emitCSource(const ir::Module& m, const std::vector<std::string>& names,
                        const HeaderInfo& header);
runtime::Tape emitTape(const ir::Module& m);

/// <top>.g (compiler/backend/gappa.cpp): the datapath, its exact mirror and L_impl, and the
/// claim |output - L_impl| <= bounds[k] for Gappa to prove; or, for a design it does not
/// model (functions, an inner saturation), no text and the reason.
struct GappaScript {
  struct Output {
    std::string port, value, law; ///< the port; its value's and L_impl's names in the script
    double bound = 0;
  };
  std::string text;
  std::string skipped; ///< why there is no script
  std::vector<Output> outputs;
};
GappaScript emitGappa(const ir::Module& m, const std::vector<std::string>& names,
                      const runtime::ExpandedLaw& law, const std::vector<double>& bounds,
                      const HeaderInfo& header);

} // namespace shiftlaw::backend
