// <top>.g: the error bound as a claim for Gappa (docs/fixed-point.md, "The Gappa certificate").
//
// Three parts, all printed from the finished module and L_impl, none from the compiler's error
// analysis:
//  - the datapath as built: each value a Gappa definition, each trunc the rounding it is
//    (fixed<-F, dn> of the operand plus its offset), each input the grid of its port
//    (fixed<-F, dn> of a real within the saturated range);
//  - its exact mirror M_*: the same expressions without the roundings;
//  - L_impl as the law states it, expanded over the inputs.
// The claim is |u - L| <= error_bound per output. The hint `u - L -> u - M_u` lets Gappa bound
// the rounding errors along the datapath's own structure; Gappa accepts such a hint only after
// normalising both sides, and it warns ("not trivially equal") when the mirror is not L_impl,
// so the certificate also checks that factoring and constant lowering kept the polynomial.
// An output's saturation only clips, and |clip(a) - clip(b)| <= |a - b|: the claim is on the
// value it clips. Functions (lookup, approx, CORDIC steps) and saturations inside the datapath
// have no Gappa model here: such a design gets no certificate, and the reason.
#include "compiler/backend/backend.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::backend {

using ir::OpKind;
using ir::ValueId;

namespace {

/// A double as Gappa reads a dyadic exactly: m b e (m 2^e).
std::string dyadic(double v) {
  if (v == 0) return "0";
  int e = 0;
  double m = std::frexp(v, &e); // v = m 2^e, 0.5 <= |m| < 1
  auto mantissa = static_cast<int64_t>(std::ldexp(m, 53));
  e -= 53;
  while (mantissa % 2 == 0) {
    mantissa /= 2;
    ++e;
  }
  return fmt::format("{}b{}", mantissa, e);
}

/// The integer k at frac F: k 2^-F.
std::string scaled(int64_t k, int frac) {
  return frac == 0 ? fmt::format("{}", k) : fmt::format("{}b{}", k, -frac);
}

/// A rational "p/q" of law_impl.json as a Gappa expression.
std::string rational(const std::string& pq) {
  auto slash = pq.find('/');
  if (slash == std::string::npos) return pq;
  return fmt::format("({}/{})", pq.substr(0, slash), pq.substr(slash + 1));
}

} // namespace

GappaScript emitGappa(const ir::Module& m, const std::vector<std::string>& names,
                      const runtime::ExpandedLaw& law, const std::vector<double>& bounds,
                      const HeaderInfo& header) {
  GappaScript g;
  if (!law.implementedFunctions.empty()) {
    g.skipped = "the law applies sin, cos or tanh, which this certificate does not model";
    return g;
  }
  std::vector<bool> isInputSat(m.size(), false), isOutputSat(m.size(), false);
  for (uint32_t i = 0; i < m.size(); ++i) {
    const ir::Op& o = m.ops[i];
    if (o.kind == OpKind::Sat && m.op(o.a).kind == OpKind::Input) isInputSat[i] = true;
  }
  for (ValueId v : m.outputValues()) {
    while (m.op(v).kind == OpKind::Reg) // the output's register, after its saturation
      v = m.op(v).a;
    if (m.op(v).kind == OpKind::Sat) isOutputSat[v.index] = true;
  }

  std::string hypotheses, datapath, mirror, goals, hints;
  // Each value's Gappa name; an input's saturation and a register are their operand.
  std::vector<std::string> hw(m.size()), exact(m.size());
  std::vector<std::string> inputName(m.inputs.size());
  for (uint32_t i = 0; i < m.size(); ++i) {
    const ir::Op& o = m.ops[i];
    const std::string& n = names[i];
    auto a = [&] { return hw[o.a.index]; };
    auto b = [&] { return hw[o.b.index]; };
    auto ma = [&] { return exact[o.a.index]; };
    auto mb = [&] { return exact[o.b.index]; };
    // A value with no rounding upstream is its own mirror (Gappa would merge the two anyway).
    auto define = [&](const std::string& h, const std::string& e) {
      datapath += fmt::format("{} = {};\n", n, h);
      hw[i] = n;
      if (h == e) {
        exact[i] = n;
        return;
      }
      mirror += fmt::format("M_{} = {};\n", n, e);
      exact[i] = "M_" + n;
    };
    switch (o.kind) {
    case OpKind::Input: {
      // The port's grid; its range is its saturation's (below), else the representable one.
      auto port = static_cast<size_t>(o.imm0);
      int frac = o.type.frac;
      int64_t lo = -(int64_t(1) << (o.type.width - 1)), hi = (int64_t(1) << (o.type.width - 1)) - 1;
      for (uint32_t j = i + 1; j < m.size(); ++j)
        if (isInputSat[j] && m.ops[j].a.index == i) {
          lo = m.ops[j].imm0;
          hi = m.ops[j].imm1;
        }
      std::string real = "X_" + n;
      hypotheses += fmt::format("{} in [{}, {}]", real, scaled(lo, frac), scaled(hi, frac));
      hypotheses += " /\\ ";
      datapath +=
          fmt::format("{} = fixed<{}, dn>({});  # input {}\n", n, -frac, real, m.inputs[port].name);
      hw[i] = exact[i] = n; // the code itself is exact: L_impl is evaluated at it
      inputName[port] = n;
      break;
    }
    case OpKind::Const:
      hw[i] = exact[i] = fmt::format("({})", scaled(o.imm0, o.type.frac));
      break;
    case OpKind::Add:
      define(fmt::format("{} + {}", a(), b()), fmt::format("{} + {}", ma(), mb()));
      break;
    case OpKind::Sub:
      define(fmt::format("{} - {}", a(), b()), fmt::format("{} - {}", ma(), mb()));
      break;
    case OpKind::Neg:
      define(fmt::format("-{}", a()), fmt::format("-{}", ma()));
      break;
    case OpKind::Mul:
      define(fmt::format("{} * {}", a(), b()), fmt::format("{} * {}", ma(), mb()));
      break;
    case OpKind::CMul:
      define(fmt::format("{} * {}", a(), scaled(o.imm0, static_cast<int>(-o.imm1))),
             fmt::format("{} * {}", ma(), scaled(o.imm0, static_cast<int>(-o.imm1))));
      break;
    case OpKind::Shift:
      define(fmt::format("{} * 1b{}", a(), o.imm0), fmt::format("{} * 1b{}", ma(), o.imm0));
      break;
    case OpKind::Reg:
      hw[i] = a();
      exact[i] = ma();
      break;
    case OpKind::Trunc: {
      int from = m.op(o.a).type.frac, to = static_cast<int>(o.imm0);
      if (to >= from) { // zero-padding: exact
        hw[i] = a();
        exact[i] = ma();
        break;
      }
      std::string offset = scaled(o.imm1, from);
      std::string operand = o.imm1 == 0 ? a() : fmt::format("({} + {})", a(), offset);
      datapath += fmt::format("{} = fixed<{}, dn>({});\n", n, -to, operand);
      hw[i] = n;
      exact[i] = ma(); // a rounding's exact value is its operand's
      // An offset rounding's error is not floor(a) - a: say how it splits.
      if (o.imm1 != 0)
        hints += fmt::format("{0} - {1} -> ({0} - ({2} + {3})) + ({2} - {4}) + {3};\n", hw[i],
                             exact[i], a(), offset, ma());
      break;
    }
    case OpKind::Sat:
      if (isInputSat[i] || isOutputSat[i]) { // the input's range; the output's clip (above)
        hw[i] = a();
        exact[i] = ma();
        break;
      }
      g.skipped = "a saturation inside the datapath, which this certificate does not model";
      return g;
    case OpKind::Output:
      break;
    default:
      g.skipped = fmt::format("a {} op, which this certificate does not model",
                              ir::opInfo(o.kind).mnemonic);
      return g;
    }
  }

  // L_impl, over the input codes' names.
  std::vector<ValueId> outs = m.outputValues();
  std::string laws, lawHints;
  for (size_t k = 0; k < outs.size(); ++k) {
    std::vector<std::string> terms;
    for (const runtime::LawTerm& t : law.implemented[k]) {
      std::string term = rational(t.coefficient);
      for (size_t v = 0; v < t.exponents.size(); ++v)
        for (int e = 0; e < t.exponents[v]; ++e)
          term += " * " + inputName[v];
      terms.push_back(term);
    }
    std::string lName = "L_" + m.outputs[k].name;
    laws += fmt::format("{} = {};\n", lName,
                        terms.empty() ? "0" : fmt::format("{}", fmt::join(terms, " + ")));
    std::string u = hw[outs[k].index], mu = exact[outs[k].index];
    goals += fmt::format("{}|{} - {}| <= {}", k ? " /\\ " : "", u, lName, dyadic(bounds[k]));
    lawHints += fmt::format("{0} - {1} -> {0} - {2};\n", u, lName, mu);
    g.outputs.push_back({m.outputs[k].name, u, lName, bounds[k]});
  }
  if (!hypotheses.empty()) hypotheses.resize(hypotheses.size() - 4); // the last " /\ "
  g.text = fmt::format(
      "# {top}.g: the error bound of {source}, as a claim Gappa proves (generated by {gen}).\n"
      "# Run `gappa {top}.g`: it exits 0 when every output's |hardware - L_impl| <= error_bound\n"
      "# holds for every input in range, and warns \"not trivially equal\" if the datapath is\n"
      "# not L_impl. docs/fixed-point.md, \"The Gappa certificate\", says how it is built.\n\n"
      "# The datapath as built: every rounding point at its format.\n{datapath}\n"
      "# Its exact mirror: the same expressions without the roundings.\n{mirror}\n"
      "# L_impl, the law the hardware approximates, over the input codes.\n{laws}\n"
      "{{ {hyp}\n  -> {goals} }}\n\n"
      "# Bound the error along the datapath's own structure (Gappa checks each rewriting: the\n"
      "# first lines, that the datapath's mirror is L_impl).\n"
      "{hints}",
      fmt::arg("top", m.top), fmt::arg("source", header.source), fmt::arg("gen", header.generator),
      fmt::arg("datapath", datapath), fmt::arg("mirror", mirror), fmt::arg("laws", laws),
      fmt::arg("hyp", hypotheses.empty() ? "1 in [1, 1]" : hypotheses), fmt::arg("goals", goals),
      fmt::arg("hints", lawHints + hints));
  return g;
}

} // namespace shiftlaw::backend
