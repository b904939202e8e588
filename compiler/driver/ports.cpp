// planPorts: every port's fixed-point format (declared, --frac-bits, or the default width) and
// every output's error target (compile.h).
#include "compiler/driver/compile.h"

#include "compiler/driver/formats.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw {

namespace {

/// A port with fewer steps than this across its range is almost surely a mistake.
constexpr int kMinPortSteps = 16;

/// How many values of format f lie in [lo, hi].
double representableSteps(const mpq_class& lo, const mpq_class& hi, const FixFormat& f) {
  double ulp = std::ldexp(1.0, -f.frac);
  double top = std::min(std::floor(toDoubleDown(hi) / ulp), std::ldexp(1.0, f.width - 1) - 1);
  double bottom = std::max(std::ceil(toDoubleUp(lo) / ulp), -std::ldexp(1.0, f.width - 1));
  return std::max(0.0, top - bottom + 1);
}

void warnIfCoarse(PortPlan& p, const Signal& s, const FixFormat& f, const char* kind) {
  double steps = representableSteps(s.lo, s.hi, f);
  if (steps >= kMinPortSteps) return;
  p.warnings.push_back(formatWarning(
      s.file, s.loc, "W-coarse-port",
      fmt::format("{} '{}' as fix({}, {}) has a step of {:g} and only {:g} value(s) in its range "
                  "[{:g}, {:g}]: give it more fraction bits",
                  kind, s.name, f.width, f.frac, std::ldexp(1.0, -f.frac), steps,
                  toDoubleDown(s.lo), toDoubleUp(s.hi))));
}

} // namespace

PortPlan planPorts(const Law& law, const CompileOptions& o) {
  PortPlan p;
  for (const auto& in : law.inputs) {
    if (in.format)
      p.inputFormats.push_back(*in.format);
    else if (o.fracBits)
      p.inputFormats.push_back({widthForFrac(in.lo, in.hi, *o.fracBits), *o.fracBits});
    else
      p.inputFormats.push_back({o.defaultWidth, fracForWidth(in.lo, in.hi, o.defaultWidth)});
  }
  for (const auto& out : law.outputs) {
    FixFormat f;
    if (out.signal.format)
      f = *out.signal.format;
    else if (o.maxError) {
      // The output rounding takes at most an eighth of the budget; the datapath gets the rest.
      int frac = static_cast<int>(std::ceil(-std::log2(*o.maxError / 8) - 1));
      // A budget near the output's whole range is met by anything: keep a usable port anyway.
      double range = toDoubleDown(out.signal.hi - out.signal.lo);
      int usable = static_cast<int>(std::ceil(std::log2(kMinPortSteps / range)));
      if (*o.maxError >= range / 2)
        p.warnings.push_back(formatWarning(
            out.signal.file, out.signal.loc, "W-loose-target",
            fmt::format("--max-error {:g} is at least half the range of output '{}' ([{:g}, "
                        "{:g}]): a constant output would meet it",
                        *o.maxError, out.signal.name, toDoubleDown(out.signal.lo),
                        toDoubleUp(out.signal.hi))));
      frac = std::max(frac, usable);
      f = {widthForFrac(out.signal.lo, out.signal.hi, frac), frac};
    } else if (o.fracBits)
      f = {widthForFrac(out.signal.lo, out.signal.hi, *o.fracBits), *o.fracBits};
    else
      f = {o.defaultWidth, fracForWidth(out.signal.lo, out.signal.hi, o.defaultWidth)};
    // Default target: one ulp, plus the gap a declared bound leaves when the format cannot
    // represent it exactly (saturation clamps to the representable value inside the range).
    mpq_class ulp = pow2(-f.frac), hiScaled = out.signal.hi / ulp, loScaled = out.signal.lo / ulp;
    mpz_class qhiInt, qloInt;
    mpz_fdiv_q(qhiInt.get_mpz_t(), hiScaled.get_num().get_mpz_t(), hiScaled.get_den().get_mpz_t());
    mpz_cdiv_q(qloInt.get_mpz_t(), loScaled.get_num().get_mpz_t(), loScaled.get_den().get_mpz_t());
    mpq_class qhi = mpq_class(qhiInt) * ulp, qlo = mpq_class(qloInt) * ulp;
    double gap =
        toDoubleUp(std::max(mpq_class(out.signal.hi - qhi), mpq_class(qlo - out.signal.lo)));
    p.targets.push_back(o.maxError ? *o.maxError : std::ldexp(1.0, -f.frac) + gap);
    p.outputFormats.push_back(f);
  }
  for (size_t i = 0; i < law.inputs.size(); ++i)
    warnIfCoarse(p, law.inputs[i], p.inputFormats[i], "input");
  for (size_t i = 0; i < law.outputs.size(); ++i)
    warnIfCoarse(p, law.outputs[i].signal, p.outputFormats[i], "output");
  for (size_t i = 0; i < law.inputs.size(); ++i)
    if (p.inputFormats[i].width > 32 || p.inputFormats[i].width < 2)
      userError(law.inputs[i].file, law.inputs[i].loc, "E-format",
                fmt::format("input '{}' would need a {}-bit port (limit 32)", law.inputs[i].name,
                            p.inputFormats[i].width));
  for (size_t i = 0; i < law.outputs.size(); ++i)
    if (p.outputFormats[i].width > 32 || p.outputFormats[i].width < 2)
      userError(law.outputs[i].signal.file, law.outputs[i].signal.loc, "E-format",
                fmt::format("output '{}' would need a {}-bit port (limit 32)",
                            law.outputs[i].signal.name, p.outputFormats[i].width));
  return p;
}

} // namespace shiftlaw
