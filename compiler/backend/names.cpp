#include "compiler/backend/backend.h"

#include <fmt/format.h>

#include <set>

namespace shiftlaw::backend {

using namespace ir;

namespace {

const std::set<std::string>& reserved() {
  // Verilog-2005 and C99 keywords that a law name could collide with, plus the fixed ports.
  static const std::set<std::string> words = {
      "always",    "and",         "assign",      "begin",     "buf",          "case",
      "casex",     "casez",       "cell",        "config",    "default",      "defparam",
      "design",    "disable",     "edge",        "else",      "end",          "endcase",
      "endconfig", "endfunction", "endgenerate", "endmodule", "endprimitive", "endspecify",
      "endtable",  "endtask",     "event",       "for",       "force",        "forever",
      "fork",      "function",    "generate",    "genvar",    "if",           "initial",
      "inout",     "input",       "integer",     "join",      "localparam",   "macromodule",
      "module",    "nand",        "negedge",     "nor",       "not",          "or",
      "output",    "parameter",   "posedge",     "reg",       "real",         "repeat",
      "signed",    "specify",     "supply0",     "supply1",   "table",        "task",
      "time",      "tri",         "unsigned",    "wait",      "while",        "wire",
      "xor",       "xnor",        "auto",        "break",     "char",         "const",
      "continue",  "do",          "double",      "enum",      "extern",       "float",
      "goto",      "inline",      "int",         "long",      "register",     "restrict",
      "return",    "short",       "sizeof",      "static",    "struct",       "switch",
      "typedef",   "union",       "void",        "volatile",  "bit",          "logic",
      "byte",      "clk",         "rst",         "in_valid",  "in_ready",     "out_valid",
      "valid_sr",  "in",          "out"};
  return words;
}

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
  std::set<std::string> taken(reserved());
  for (const auto& p : m.inputs)
    taken.insert(p.name);
  for (const auto& p : m.outputs)
    taken.insert(p.name);
  std::vector<std::string> names(m.size());
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    if (op.kind == OpKind::Output) continue;
    std::string base = op.name.empty() ? fmt::format("t{}", i) : sanitize(op.name);
    if (op.kind == OpKind::Input) base += "_q";
    if (base.size() > 60) base = base.substr(0, 60);
    std::string name = base;
    for (int k = 1; taken.count(name); ++k)
      name = fmt::format("{}_{}", base, k);
    taken.insert(name);
    names[i] = name;
  }
  return names;
}

} // namespace shiftlaw::backend
