#include "compiler/backend/backend.h"
#include "compiler/law/identifiers.h"

#include <fmt/format.h>

#include <cctype>
#include <set>

namespace shiftlaw::backend {

using namespace ir;

namespace {

std::string sanitize(const std::string& raw) {
  std::string s;
  for (char c : raw)
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "v_" + s;
  if (s[0] == '_') s = "v" + s; // leading underscores are reserved in C
  return s;
}

} // namespace

std::vector<std::string> prepareNames(const Module& m) {
  // Besides a name n, the Verilog backend may declare n_sum (an offset rounding), n_ppIJ (the
  // partial products of a split multiply) and, for an output port p, p_r (its register under
  // --dsp): a name is free only when its whole family is.
  std::set<std::string> taken = {"in", "out"}; // the C model's parameters
  for (const auto& p : m.inputs)
    taken.insert(p.name);
  for (const auto& p : m.outputs)
    taken.insert(p.name);
  auto isFree = [&](const std::string& n) {
    if (isReservedIdentifier(n) || taken.count(n) || taken.count(n + "_sum")) return false;
    if (n.rfind("sl_rom", 0) == 0) return false; // the function tables' memories
    auto pp = taken.lower_bound(n + "_pp");
    if (pp != taken.end() && pp->rfind(n + "_pp", 0) == 0) return false;
    // n itself must not be a derived name of a name already taken.
    for (const std::string& suffix : {"_sum", "_r"})
      if (n.size() > suffix.size() &&
          n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0 &&
          taken.count(n.substr(0, n.size() - suffix.size())))
        return false;
    // ... nor b_ppIJ (digits only after _pp) of a taken b.
    size_t at = n.rfind("_pp");
    if (at == std::string::npos || at + 3 == n.size()) return true;
    for (size_t k = at + 3; k < n.size(); ++k)
      if (!std::isdigit(static_cast<unsigned char>(n[k]))) return true;
    return !taken.count(n.substr(0, at));
  };
  auto claim = [&](std::string base) {
    if (base.size() > 60) base = base.substr(0, 60);
    std::string name = base;
    for (int k = 1; !isFree(name); ++k)
      name = fmt::format("{}_{}", base, k);
    taken.insert(name);
    return name;
  };
  std::vector<std::string> names(m.size());
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    if (op.kind == OpKind::Output) continue;
    std::string base = op.name.empty() ? fmt::format("t{}", i) : sanitize(op.name);
    if (op.kind == OpKind::Input) base += "_q";
    names[i] = claim(base);
  }
  // An output's register (--dsp schedules): p_r unless a law name took it.
  for (uint32_t i = 0; i < m.size(); ++i)
    if (m.ops[i].kind == OpKind::Output)
      names[i] = claim(m.outputs[static_cast<size_t>(m.ops[i].imm0)].name + "_r");
  return names;
}

} // namespace shiftlaw::backend
