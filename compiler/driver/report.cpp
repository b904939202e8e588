#include "compiler/driver/report.h"

#include "compiler/backend/backend.h"
#include "compiler/passes/function_table.h"
#include "compiler/passes/passes.h"
#include "compiler/targets/targets.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace shiftlaw {

using nlohmann::ordered_json;

namespace {

/// How each sin/cos/tanh was implemented: found from its approx op, whose implementation is
/// everything between it and its argument (the lookups and the lowbits among them).
ordered_json functionsJson(const ir::Module& m, const Law& law, const ImplementedLaw& impl,
                           const TargetCaps& caps) {
  ordered_json all = ordered_json::array();
  for (uint32_t i = 0; i < m.size(); ++i) {
    const ir::Op& op = m.ops[i];
    if (op.kind != ir::OpKind::Approx) continue;
    std::vector<uint32_t> work{op.b.index}, tables;
    std::vector<bool> seen(m.size(), false);
    int segmentBits = 0, multiplies = 0, adders = 0, csigns = 0, lastShift = 0, angleSteps = 0;
    bool magnitude = false, quarterFold = false; // a table's symmetry folds
    bool turns = false;                          // its argument reduced to a fraction of a turn
    bool clamped = false; // tanh's argument clamped where the function has come to +-1
    std::vector<bool> turnBits(m.size(), false);
    while (!work.empty()) {
      uint32_t v = work.back();
      work.pop_back();
      if (v <= op.a.index || seen[v]) continue;
      seen[v] = true;
      const ir::Op& o = m.ops[v];
      if (o.kind == ir::OpKind::Lookup) tables.push_back(v);
      // w = 1/2 - t, t the fraction of a turn (the low bits of the argument in turns): a table
      // indexed by turns (build-dataflow's turnsInput). Its subtrahend is seen after it.
      if (o.kind == ir::OpKind::Sub && m.op(o.a).kind == ir::OpKind::Const &&
          m.op(o.b).kind == ir::OpKind::LowBits)
        turnBits[o.b.index] = turns = true;
      if (o.kind == ir::OpKind::LowBits && !turnBits[v]) segmentBits = static_cast<int>(o.imm0);
      if (o.kind == ir::OpKind::Sat) clamped = true;
      if (o.kind == ir::OpKind::Mul) ++multiplies;
      if (o.kind == ir::OpKind::CSign) ++csigns;
      // |x| (csign(x, x)) folds by odd/even symmetry; H - |H - |x|| also about pi/2.
      if (o.kind == ir::OpKind::CSign && o.a == o.b) magnitude = true;
      if (o.kind == ir::OpKind::Sub && m.op(o.a).kind == ir::OpKind::Const &&
          m.op(o.b).kind == ir::OpKind::CSign && m.op(o.b).a == m.op(o.b).b)
        quarterFold = true;
      if (o.kind == ir::OpKind::Add || o.kind == ir::OpKind::Sub || o.kind == ir::OpKind::Neg ||
          (o.kind == ir::OpKind::Trunc && o.imm1 != 0))
        ++adders;
      // CORDIC step i >= 1 floors x / 2^i and y / 2^i; every turn but the last steps the
      // angle: z - csign(c, z).
      if (o.kind == ir::OpKind::Trunc && m.op(o.a).kind == ir::OpKind::Shift)
        lastShift = std::max(lastShift, static_cast<int>(-m.op(o.a).imm0));
      if (o.kind == ir::OpKind::Sub && m.op(o.b).kind == ir::OpKind::CSign && m.op(o.b).b == o.a &&
          m.op(m.op(o.b).a).kind == ir::OpKind::Const)
        ++angleSteps;
      for (ir::ValueId x : {o.a, o.b})
        if (x.valid()) work.push_back(x.index);
    }
    ordered_json j;
    auto f = std::find_if(law.functions.begin(), law.functions.end(),
                          [&](const FunctionUse& u) { return u.ident == op.name; });
    j["name"] = f != law.functions.end() ? f->name : op.name;
    if (f != law.functions.end()) {
      size_t k = static_cast<size_t>(f - law.functions.begin());
      std::vector<std::string> names = law.varNames();
      names.resize(law.numBaseVars());
      ordered_json terms = ordered_json::array();
      for (const auto& [mono, c] : impl.law.functions[k].argument.terms())
        terms.push_back({{"monomial", monomialName(mono, names)},
                         {"coefficient", toDouble(f->argument.coefficient(mono))},
                         {"implemented", toDouble(c)}});
      j["argument"] = terms;
    }
    j["argument_frac"] = m.op(op.a).type.frac;
    if (csigns > 0 && tables.empty()) { // the shift-add CORDIC (cordic.h), shared by sin/cos
      j["implementation"] = "cordic";
      j["steps"] = lastShift + 1;
      j["quarter_turns"] = angleSteps - lastShift;
      j["adders"] = adders;
      j["multiplies"] = multiplies;
      if (caps.countsBlockRams()) j["ebr_blocks"] = 0;
      j["bound"] = std::ldexp(static_cast<double>(op.imm1), -(op.type.frac + ir::kApproxGuardBits));
      all.push_back(j);
      continue;
    }
    j["implementation"] = "table";
    j["symmetry"] = quarterFold ? "quarter-wave" : magnitude ? "half-wave" : "none";
    j["range_reduction"] = turns ? "turns" : clamped ? "clamp" : "none";
    j["segment_bits"] = segmentBits;
    j["interpolation"] = segmentBits > 0 ? "linear" : "none";
    j["multiplies"] = multiplies;
    ordered_json ts = ordered_json::array();
    int blocks = 0;
    for (uint32_t t : tables) {
      const ir::RomTable& table = m.tables[static_cast<size_t>(m.ops[t].imm0)];
      int w = m.ops[t].type.width;
      int ebrs = passes::romBlocks4K(table.values.size(), w);
      ts.push_back({{"name", table.name}, {"entries", table.values.size()}, {"bits", w}});
      if (caps.countsBlockRams()) ts.back()["memory"] = ebrs > 0 ? "ebr" : "logic";
      blocks += ebrs;
    }
    j["tables"] = ts;
    if (caps.countsBlockRams()) j["ebr_blocks"] = blocks;
    j["bound"] = std::ldexp(static_cast<double>(op.imm1), -(op.type.frac + ir::kApproxGuardBits));
    all.push_back(j);
  }
  return all;
}

} // namespace

nlohmann::ordered_json reportJson(const ReportInputs& r) {
  const ir::Module& m = *r.module;
  ordered_json j;
  j["top"] = r.top;
  j["generator"] = "shiftlaw " SHIFTLAW_VERSION;
  j["source"] = r.law->source;
  auto ports = [](const std::vector<ir::Port>& ps) {
    ordered_json a = ordered_json::array();
    for (const auto& p : ps)
      a.push_back({{"name", p.name},
                   {"width", p.format.width},
                   {"frac", p.format.frac},
                   {"lo", p.lo},
                   {"hi", p.hi}});
    return a;
  };
  j["inputs"] = ports(m.inputs);
  j["outputs"] = ports(m.outputs);
  j["latency_cycles"] = r.latency;
  j["initiation_interval"] = r.initiationInterval;
  j["error_bound"] = r.errorBound;
  j["coeff_error"] = r.coeffError;
  j["error_bound_per_output"] = r.errorBoundPerOutput;
  j["coeff_error_per_output"] = r.coeffErrorPerOutput;
  // Where the bound is largest (the subdivision's worst sub-boxes, in input units): verify
  // draws part of its vectors there.
  j["error_bound_boxes"] = nlohmann::ordered_json::array();
  if (r.worstBoxes)
    for (const passes::BoundBox& b : *r.worstBoxes) {
      nlohmann::ordered_json box, ranges = nlohmann::ordered_json::object();
      for (size_t k = 0; k < m.inputs.size(); ++k)
        if (std::isfinite(b.ranges[k].lo) && std::isfinite(b.ranges[k].hi))
          ranges[m.inputs[k].name] = {b.ranges[k].lo, b.ranges[k].hi};
      box["inputs"] = ranges;
      box["bound_per_output"] = b.bound;
      j["error_bound_boxes"].push_back(box);
    }
  int mults = 0, adders = 0, shifts = 0, registers = 0, registerBits = 0, consts = 0;
  int delayLines = 0, delayLineBlocks = 0;
  long delayLineBits = 0; // flip-flops the block-RAM delay lines stand in for
  for (const auto& op : m.ops) {
    switch (op.kind) {
    case ir::OpKind::Mul:
      ++mults;
      break;
    case ir::OpKind::Add:
    case ir::OpKind::Sub:
    case ir::OpKind::Neg:
      ++adders;
      break;
    case ir::OpKind::Trunc:
      adders += op.imm1 != 0;
      break;
    case ir::OpKind::Shift:
      ++shifts;
      break;
    case ir::OpKind::Const:
      ++consts;
      break;
    default:
      break;
    }
    bool shared = r.sharedDsps >= 0 && (op.kind == ir::OpKind::Mul || op.kind == ir::OpKind::Input);
    if (op.kind == ir::OpKind::Reg && op.imm0 >= 2) {
      ++delayLines;
      delayLineBlocks += passes::delayLineBlocks(op.type.width);
      delayLineBits += static_cast<long>(op.type.width) * op.imm0;
    } else if ((m.stage.pipelined && ir::producesRegister(m, op)) || shared) {
      ++registers;
      registerBits += op.type.width;
    }
  }
  int dspMults = r.sharedDsps >= 0 ? r.sharedDsps : mults;
  int splitProducts = 0;
  if (r.splitPortA > 0) {
    dspMults = 0;
    for (uint32_t i = 0; i < m.size(); ++i) {
      if (m.ops[i].kind != ir::OpKind::Mul) continue;
      int n = passes::dspMultipliesOf(m, i);
      dspMults += n;
      splitProducts += n > 1;
    }
  }
  const TargetCaps& caps = targetCaps(r.target);
  int preAdders = caps.preAdder ? passes::countPreAdders(m, caps.mulWidthA) : 0;
  j["ops"] = {{"dsp_mults", dspMults},
              {"mul_ops", mults},
              {"pre_adders", preAdders},
              {"adders", adders},
              {"shifts", shifts},
              {"registers", registers},
              {"register_bits", registerBits},
              {"block_ram_delay_lines", delayLines},
              {"block_ram_delay_blocks", delayLineBlocks},
              {"block_ram_delay_bits", delayLineBits},
              {"constants", consts}};
  ordered_json terms = ordered_json::array();
  for (const auto& t : r.impl->terms) {
    ordered_json e = {{"output", r.law->outputs[t.output].signal.name},
                      {"monomial", t.monomial},
                      {"coefficient", toDouble(t.requested)},
                      {"implemented", toDouble(t.implemented)},
                      {"implemented_exact", exactText(t.implemented)}};
    if (isDyadic(t.implemented)) e["signed_digits"] = csdDigits(t.implemented).size();
    terms.push_back(e);
  }
  j["terms"] = terms;
  j["functions"] = functionsJson(m, *r.law, *r.impl, caps);
  ordered_json stages = ordered_json::array();
  for (size_t s = 0; s < r.impl->law.stages.size(); ++s) {
    std::vector<std::string> names = r.law->varNames();
    names.resize(r.law->numBaseVars());
    ordered_json coeffs = ordered_json::array();
    for (const auto& [mono, c] : r.impl->law.stages[s].affine.terms())
      coeffs.push_back({{"monomial", monomialName(mono, names)},
                        {"coefficient", toDouble(r.law->stages[s].affine.coefficient(mono))},
                        {"implemented", toDouble(c)}});
    stages.push_back({{"name", r.law->stages[s].name}, {"terms", coeffs}});
  }
  j["stages"] = stages;
  j["coeff_policy"] = r.coeffPolicy;
  j["schedule"] = r.sharedDsps >= 0 ? "dsp-shared" : "pipelined";
  if (r.tiling)
    j["tiling"] = {{"method", r.tiling->method},
                   {"multiplies", r.tiling->multiplies},
                   {"proven_optimal", r.tiling->provenOptimal},
                   {"search_configurations", r.tiling->configurations}};
  j["target"] = r.target;
  j["dsp_port_widths"] = {caps.mulWidthA, caps.mulWidthB};
  j["narrowed_operands"] = r.narrowedOperands;
  // How products wider than the DSP ports were fitted: narrowed (floored operands, inside the
  // error bound) or split into port-sized partial products (exact, more DSPs).
  j["wide_products"] = r.splitPortA > 0 ? "split" : "narrowed";
  j["split_products"] = splitProducts;
  j["internal_frac"] = r.internalFrac;
  j["keep_frac"] = r.keepFrac;
  j["precision"] = {{"mode", r.perNodePrecision ? "per-node" : "global"}};
  if (r.perNodePrecision) {
    j["precision"]["free_roundings"] = r.allocation.roundings;
    j["precision"]["datapath_bits_at_internal_frac"] = r.allocation.bitsBefore;
    j["precision"]["datapath_bits"] = r.allocation.bitsAfter;
    j["precision"]["work_budget_reached"] = r.allocation.workBudgetReached;
  }
  if (r.sharedDsps < 0)
    j["delay_bits"] = {{"scheduled", r.delayBits}, {"as_soon_as_possible", r.asapDelayBits}};
  j["rounding"] = r.perNodePrecision
                      ? "floor at every internal trunc, each at its own fraction bits (precision); "
                        "outputs round with a centring offset, then saturate"
                      : "floor at every internal trunc; outputs round with a centring offset, then "
                        "saturate";
  ordered_json passes = ordered_json::array();
  for (const auto& p : r.passes)
    passes.push_back({{"name", p.name}, {"ops", p.opsAfter}});
  j["passes"] = passes;
  if (r.warnings && !r.warnings->empty()) {
    // The first line of each: the source line and caret are for terminals.
    nlohmann::ordered_json w = nlohmann::ordered_json::array();
    for (const auto& text : *r.warnings)
      w.push_back(text.substr(0, text.find('\n')));
    j["warnings"] = w;
  }
  return j;
}

runtime::ExpandedLaw expandedLaw(const Law& requested, const Law& implemented) {
  runtime::ExpandedLaw e;
  for (const auto& in : implemented.inputs)
    e.inputs.push_back({in.name, in.lo.get_str(), in.hi.get_str()});
  for (const auto& out : implemented.outputs)
    e.outputs.push_back({out.signal.name, out.signal.lo.get_str(), out.signal.hi.get_str()});
  auto polynomials = [](const Law& law) {
    std::vector<runtime::LawPolynomial> all;
    for (const auto& p : law.expandedOutputs()) {
      runtime::LawPolynomial terms;
      for (const auto& [m, c] : p.terms())
        terms.push_back({std::vector<int>(m.begin(), m.end()), c.get_str()});
      all.push_back(std::move(terms));
    }
    return all;
  };
  e.implemented = polynomials(implemented);
  e.requested = polynomials(requested);
  auto functions = [](const Law& law) {
    std::vector<runtime::LawFunction> all;
    for (const auto& f : law.functions) {
      runtime::LawFunction fn{functionName(f.function), {}};
      for (const auto& [m, c] : f.argument.terms())
        fn.argument.push_back({std::vector<int>(m.begin(), m.end()), c.get_str()});
      all.push_back(std::move(fn));
    }
    return all;
  };
  e.implementedFunctions = functions(implemented);
  e.requestedFunctions = functions(requested);
  return e;
}

} // namespace shiftlaw
