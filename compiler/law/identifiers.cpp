#include "compiler/law/identifiers.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <string>

namespace shiftlaw {

namespace {

const std::set<std::string, std::less<>>& keywords() {
  static const std::set<std::string, std::less<>> words = {
      // Verilog-2005 (IEEE 1364-2005, Annex B).
      "always", "and", "assign", "automatic", "begin", "buf", "bufif0", "bufif1", "case", "casex",
      "casez", "cell", "cmos", "config", "deassign", "default", "defparam", "design", "disable",
      "edge", "else", "end", "endcase", "endconfig", "endfunction", "endgenerate", "endmodule",
      "endprimitive", "endspecify", "endtable", "endtask", "event", "for", "force", "forever",
      "fork", "function", "generate", "genvar", "highz0", "highz1", "if", "ifnone", "incdir",
      "include", "initial", "inout", "input", "instance", "integer", "join", "large", "liblist",
      "library", "localparam", "macromodule", "medium", "module", "nand", "negedge", "nmos", "nor",
      "noshowcancelled", "not", "notif0", "notif1", "or", "output", "parameter", "pmos", "posedge",
      "primitive", "pull0", "pull1", "pulldown", "pullup", "pulsestyle_ondetect",
      "pulsestyle_onevent", "rcmos", "real", "realtime", "reg", "release", "repeat", "rnmos",
      "rpmos", "rtran", "rtranif0", "rtranif1", "scalared", "showcancelled", "signed", "small",
      "specify", "specparam", "strong0", "strong1", "supply0", "supply1", "table", "task", "time",
      "tran", "tranif0", "tranif1", "tri", "tri0", "tri1", "triand", "trior", "trireg", "unsigned",
      "use", "uwire", "vectored", "wait", "wand", "weak0", "weak1", "while", "wire", "wor", "xnor",
      "xor",
      // SystemVerilog-2017 (IEEE 1800-2017, Annex B), beyond Verilog-2005.
      "accept_on", "alias", "always_comb", "always_ff", "always_latch", "assert", "assume",
      "before", "bind", "bins", "binsof", "bit", "break", "byte", "chandle", "checker", "class",
      "clocking", "const", "constraint", "context", "continue", "cover", "covergroup", "coverpoint",
      "cross", "dist", "do", "endchecker", "endclass", "endclocking", "endgroup", "endinterface",
      "endpackage", "endprogram", "endproperty", "endsequence", "enum", "eventually", "expect",
      "export", "extends", "extern", "final", "first_match", "foreach", "forkjoin", "global", "iff",
      "ignore_bins", "illegal_bins", "implements", "implies", "import", "inside", "int",
      "interconnect", "interface", "intersect", "join_any", "join_none", "let", "local", "logic",
      "longint", "matches", "modport", "nettype", "new", "nexttime", "null", "package", "packed",
      "priority", "program", "property", "protected", "pure", "rand", "randc", "randcase",
      "randsequence", "ref", "reject_on", "restrict", "return", "s_always", "s_eventually",
      "s_nexttime", "s_until", "s_until_with", "sequence", "shortint", "shortreal", "soft", "solve",
      "static", "string", "strong", "struct", "super", "sync_accept_on", "sync_reject_on", "tagged",
      "this", "throughout", "timeprecision", "timeunit", "type", "typedef", "union", "unique",
      "unique0", "until", "until_with", "untyped", "var", "virtual", "void", "wait_order", "weak",
      "wildcard", "with", "within",
      // C99, beyond the above.
      "auto", "char", "double", "float", "goto", "inline", "long", "register", "short", "sizeof",
      "switch", "volatile", "_Bool", "_Complex", "_Imaginary",
      // C++ (the C model may be compiled as C++), beyond the above.
      "alignas", "alignof", "and_eq", "asm", "bitand", "bitor", "bool", "catch", "char16_t",
      "char32_t", "char8_t", "compl", "concept", "consteval", "constexpr", "constinit",
      "const_cast", "co_await", "co_return", "co_yield", "decltype", "delete", "dynamic_cast",
      "explicit", "false", "friend", "mutable", "namespace", "noexcept", "not_eq", "nullptr",
      "operator", "or_eq", "private", "public", "reinterpret_cast", "requires", "static_assert",
      "static_cast", "template", "thread_local", "throw", "true", "try", "typeid", "typename",
      "using", "wchar_t", "xor_eq",
      // Names the C model's code itself uses.
      "int8_t", "int16_t", "int32_t", "int64_t", "uint8_t", "uint16_t", "uint32_t", "uint64_t",
      "size_t", "NULL", "main", "SL_SHL", "SL_ASR"};
  return words;
}

bool isDspSignal(std::string_view s) {
  // dspK_a, dspK_b, dspK_p: the shared multipliers of a --dsp schedule.
  if (s.size() < 6 || s.substr(0, 3) != "dsp") return false;
  size_t i = 3;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])))
    ++i;
  return i > 3 && i + 2 == s.size() && s[i] == '_' &&
         (s[i + 1] == 'a' || s[i + 1] == 'b' || s[i + 1] == 'p');
}

} // namespace

std::vector<std::string> targetKeywords() {
  return {keywords().begin(), keywords().end()};
}

bool isTargetKeyword(std::string_view name) {
  return keywords().count(name) > 0;
}

bool isBackendName(std::string_view name) {
  static const std::set<std::string, std::less<>> fixed = {"clk",      "rst",         "in_valid",
                                                           "in_ready", "out_valid",   "valid_sr",
                                                           "state",    "out_valid_r", "_unused_ok"};
  return fixed.count(name) > 0 || isDspSignal(name);
}

} // namespace shiftlaw
