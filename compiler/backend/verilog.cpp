// Verilog-2005 emission (read-only). The top module follows DESIGN 1.3.
//
// Every add, sub and neg is computed at its own result width W, with operands sign-extended
// (or, where the range analysis allows, cut) to W explicitly: two's-complement arithmetic at one
// width does not depend on signedness in Verilog. Yet an add's operands are written $signed: yosys
// 0.23 packs an add that feeds a multiply into the DSP48E1's 25-bit pre-adder and extends an
// unsigned add's operands there with zeros (verify --netlist found it). A multiply is the
// exception: it is written `a * b` on the signed operands themselves, declared at the natural
// width wa + wb. Explicitly sign-extended multiplier operands make yosys 0.23's ice40_dsp
// matcher assert when one DSP result feeds another multiplier (tests/test_hardware.cpp).
// Registered ops (ir::producesRegister) share one always block; wiring ops are wires. A
// dsp-shared module (schedule-dsp) muxes each DSP's operands by the step in its muls'
// bindings; a mul bound to DSP ports (split-wide-products) is written as partial products.
// How an op is built, where the IR offers a choice, is the op's flags (ir::OpFlags), set by the
// passes after the schedule: fused csigns, early compares, inputs saturated on load, a sum
// operand first. Bits no one reads are collected into `_unused_ok`, Verilator's idiom for
// intended waste, so the output is clean under `verilator --lint-only -Wall`.
#include "compiler/backend/backend.h"
#include "compiler/targets/mul_split.h"
#include "support/text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <utility>

namespace shiftlaw::backend {

using namespace ir;

namespace {

std::string literal(int width, int64_t v) {
  if (v < 0)
    return fmt::format("-{}'sd{}", width, static_cast<uint64_t>(0) - static_cast<uint64_t>(v));
  return fmt::format("{}'sd{}", width, v);
}

/// A Verilog expression as signed: a declared signal is already; a concatenation or a
/// part-select is unsigned whatever its bits.
std::string asSigned(const std::string& expr) {
  bool identifier = !expr.empty() && std::all_of(expr.begin(), expr.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
  return identifier ? expr : fmt::format("$signed({})", expr);
}

std::string decl(int width) {
  return width == 1 ? "" : fmt::format("[{}:0] ", width - 1);
}

std::string formatRange(const Port& p) {
  return fmt::format("fix<{},{}> in [{}, {}]", p.format.width, p.format.frac, p.lo, p.hi);
}

class VerilogEmitter {
public:
  VerilogEmitter(const Module& m, const std::vector<std::string>& names, const HeaderInfo& h)
      : m_(m), names_(names), h_(h), signOnly_(m.size(), false) {}

  std::string run() {
    header();
    ports();
    roms();
    for (uint32_t i = 0; i < m_.size(); ++i)
      emitOp(i);
    if (shared()) sharedUnits();
    body_ += "\n  always @(posedge clk) begin\n" + regs_ + "  end\n";
    std::string out = head_ + decls_ + body_;
    if (!unused_.empty())
      out += fmt::format("\n  // Bits dropped on purpose (rounding, proven-redundant sign bits).\n"
                         "  wire _unused_ok = &{{1'b0, {}}};\n",
                         fmt::join(unused_, ", "));
    out += "endmodule\n\n`default_nettype wire\n";
    return out;
  }

private:
  const Op& op(ValueId v) const { return m_.op(v); }
  bool used(uint32_t i) const {
    return std::any_of(m_.ops.begin(), m_.ops.end(),
                       [&](const Op& o) { return o.a.index == i || o.b.index == i; });
  }
  /// The declared width of a value's signal: its type's, except a product's (wa + wb).
  int width(ValueId v) const { return signalWidth(m_, v); }

  /// Value v as exactly `w` bits: sign-extended, or its low bits when the analysis proved the
  /// dropped bits are sign copies (the op's own result range fits w bits).
  std::string ext(ValueId v, int w) {
    const std::string& n = names_[v.index];
    int wv = width(v);
    if (wv == w) return n;
    if (wv < w) {
      if (wv == 1) return fmt::format("{{{}{{{}}}}}", w, n);
      return fmt::format("{{{{{}{{{}[{}]}}}}, {}}}", w - wv, n, wv - 1, n);
    }
    unused_.push_back(w == wv - 1 ? fmt::format("{}[{}]", n, wv - 1)
                                  : fmt::format("{}[{}:{}]", n, wv - 1, w));
    return w == 1 ? fmt::format("{}[0]", n) : fmt::format("{}[{}:0]", n, w - 1);
  }

  /// Value v times 2^s (s >= 0) as exactly `w` bits.
  std::string extShifted(ValueId v, int s, int w) {
    if (s == 0) return ext(v, w);
    if (s >= w) {
      unused_.push_back(names_[v.index]);
      return fmt::format("{}'d0", w);
    }
    return fmt::format("{{{}, {}'d0}}", ext(v, w - s), s);
  }

  /// Bits [lo, lo + w) of an expression `n` that is `wn` bits wide, sign-extended if needed.
  std::string slice(const std::string& n, int wn, int lo, int w) {
    if (lo >= wn) { // every bit below the sign is dropped: the floor is the sign, extended
      if (wn > 1)
        unused_.push_back(wn == 2 ? fmt::format("{}[0]", n) : fmt::format("{}[{}:0]", n, wn - 2));
      return w == 1 ? fmt::format("{}[{}]", n, wn - 1)
                    : fmt::format("{{{}{{{}[{}]}}}}", w, n, wn - 1);
    }
    if (lo > 0)
      unused_.push_back(lo == 1 ? fmt::format("{}[0]", n) : fmt::format("{}[{}:0]", n, lo - 1));
    int top = lo + w - 1;
    if (top <= wn - 1) {
      if (top < wn - 1)
        unused_.push_back(top + 1 == wn - 1 ? fmt::format("{}[{}]", n, wn - 1)
                                            : fmt::format("{}[{}:{}]", n, wn - 1, top + 1));
      return w == 1 ? fmt::format("{}[{}]", n, lo) : fmt::format("{}[{}:{}]", n, top, lo);
    }
    int have = wn - lo; // bits available, then sign-extend
    std::string bits =
        have == 1 ? fmt::format("{}[{}]", n, lo) : fmt::format("{}[{}:{}]", n, wn - 1, lo);
    return fmt::format("{{{{{}{{{}[{}]}}}}, {}}}", w - have, n, wn - 1, bits);
  }

  /// The sign bit of v (a csign's select); when nothing else reads v, its other bits are
  /// marked unused.
  std::string signBit(ValueId v) {
    const std::string& n = names_[v.index];
    int wv = width(v);
    bool onlySign = true;
    for (const Op& o : m_.ops)
      if (o.a == v || (o.b == v && o.kind != OpKind::CSign)) onlySign = false;
    if (onlySign && wv > 1 && !signOnly_[v.index]) {
      signOnly_[v.index] = true;
      unused_.push_back(wv == 2 ? fmt::format("{}[0]", n) : fmt::format("{}[{}:0]", n, wv - 2));
    }
    return wv == 1 ? n : fmt::format("{}[{}]", n, wv - 1);
  }

  /// The low k bits of value v times 2^sh (sh >= 0: the binary point moved right).
  std::string lowBitsOf(ValueId v, int sh, int k) {
    if (sh >= k) {
      unused_.push_back(names_[v.index]);
      return fmt::format("{}'d0", k);
    }
    std::string bits = slice(names_[v.index], width(v), 0, k - sh);
    return sh == 0 ? bits : fmt::format("{{{}, {}'d0}}", bits, sh);
  }

  void header() {
    head_ += fmt::format("// {}: generated by {} from {}. Do not edit.\n", m_.top, h_.generator,
                         h_.source);
    head_ += "//\n// Law (as written):\n";
    for (const auto& s : h_.statements)
      head_ += "//   " + s + "\n";
    head_ +=
        "//\n// Ports (a value v with frac F means v * 2^-F; inputs saturate to their range):\n";
    for (const auto& p : m_.inputs)
      head_ += fmt::format("//   input  {:<10} {}\n", p.name, formatRange(p));
    for (const auto& p : m_.outputs)
      head_ += fmt::format("//   output {:<10} {}, saturating\n", p.name, formatRange(p));
    head_ +=
        fmt::format("//\n// error_bound = {:.6g} (proven: |output - clip(L_impl(x))| for every "
                    "representable x in range)\n",
                    h_.errorBound);
    head_ += fmt::format("// coeff_error = {:.6g} (proven: |clip(L_impl(x)) - clip(L(x))|)\n",
                         h_.coeffError);
    if (shared())
      head_ += fmt::format(
          "// latency = {0} cycles, initiation interval = {0}: {1} multiplies share {2} DSP "
          "multiplier(s) over {3} steps\n\n",
          h_.latency, countMuls(), m_.dspUnits(), m_.dspSteps());
    else
      head_ +=
          fmt::format("// latency = {}, initiation interval = 1\n\n", plural(h_.latency, "cycle"));
    head_ += "`default_nettype none\n\n";
  }

  void ports() {
    head_ += fmt::format("module {} (\n", m_.top);
    std::vector<std::string> lines = {"  input  wire clk", "  input  wire rst",
                                      "  input  wire in_valid", "  output wire in_ready"};
    for (const auto& p : m_.inputs)
      lines.push_back(fmt::format("  input  wire signed {}{}", decl(p.format.width), p.name));
    lines.push_back("  output wire out_valid");
    for (const auto& p : m_.outputs)
      lines.push_back(fmt::format("  output wire signed {}{}", decl(p.format.width), p.name));
    head_ += fmt::format("{}\n);\n\n", fmt::join(lines, ",\n"));
    int l = h_.latency;
    if (shared()) {
      sharedControl();
    } else {
      head_ += "  assign in_ready = 1'b1;\n\n";
      head_ += fmt::format("  // One valid bit per pipeline stage; rst clears them.\n"
                           "  reg {}valid_sr;\n",
                           decl(l));
      head_ += "  always @(posedge clk) begin\n";
      head_ += fmt::format("    if (rst) valid_sr <= {}'d0;\n", l);
      head_ += l == 1 ? "    else valid_sr <= in_valid;\n"
                      : fmt::format("    else valid_sr <= {{valid_sr[{}:0], in_valid}};\n", l - 2);
      head_ += "  end\n";
      head_ += fmt::format("  assign out_valid = valid_sr{};\n\n",
                           l == 1 ? "" : fmt::format("[{}]", l - 1));
    }
    // Ports no op reads still exist (DESIGN 1.3 fixes them); mark them as unused on purpose.
    std::vector<bool> used(m_.inputs.size(), false);
    for (const auto& o : m_.ops)
      if (o.kind == OpKind::Input) used[static_cast<size_t>(o.imm0)] = true;
    for (size_t i = 0; i < used.size(); ++i)
      if (!used[i]) unused_.push_back(m_.inputs[i].name);
  }

  /// The function tables, as initialised memories: read through a register (pipelined) they
  /// become block RAM (iCE40 SB_RAM40_4K, xc7 RAMB18), read directly (--dsp) logic.
  void roms() {
    for (size_t t = 0; t < m_.tables.size(); ++t) {
      const RomTable& table = m_.tables[t];
      int w = 2;
      for (const Op& o : m_.ops)
        if (o.kind == OpKind::Lookup && static_cast<size_t>(o.imm0) == t)
          w = std::max(w, o.type.width);
      romWidth_.push_back(w);
      decls_ += fmt::format("  // {}: {} entries, addressed by the index's low {} bits\n"
                            "  reg signed {}sl_rom{} [0:{}];\n  initial begin\n",
                            table.name, table.values.size(), table.addrBits, decl(w), t,
                            table.values.size() - 1);
      for (size_t k = 0; k < table.values.size(); ++k)
        decls_ += fmt::format("    sl_rom{}[{}] = {};\n", t, k, literal(w, table.values[k]));
      decls_ += "  end\n";
    }
  }

  int countMuls() const {
    return static_cast<int>(std::count_if(m_.ops.begin(), m_.ops.end(),
                                          [](const Op& o) { return o.kind == OpKind::Mul; }));
  }

  bool shared() const { return m_.stage.dspShared; }

  int stateWidth() const {
    int w = 1;
    while ((1 << w) <= m_.dspSteps() + 1)
      ++w;
    return w;
  }
  std::string state(int v) const { return fmt::format("{}'d{}", stateWidth(), v); }

  /// state 0: idle (in_ready); 1..steps: the multiply steps; steps + 1: the outputs register.
  void sharedControl() {
    int last = m_.dspSteps() + 1;
    head_ += fmt::format(
        "  // Step counter: 0 idle, 1..{0} multiply steps, {1} outputs.\n"
        "  reg [{2}:0] state;\n  reg out_valid_r;\n"
        "  assign in_ready = (state == {3});\n  assign out_valid = out_valid_r;\n"
        "  always @(posedge clk) begin\n"
        "    if (rst) begin\n      state <= {3};\n      out_valid_r <= 1'b0;\n    end else begin\n"
        "      out_valid_r <= (state == {4});\n"
        "      if (state == {3}) begin\n        if (in_valid) state <= {5};\n      end\n"
        "      else if (state == {4}) state <= {3};\n      else state <= state + {5};\n"
        "    end\n  end\n\n",
        m_.dspSteps(), last, stateWidth() - 1, state(0), state(last), state(1));
  }

  /// The shared multipliers: operand muxes by step, one product each.
  void sharedUnits() {
    for (int k = 0; k < m_.dspUnits(); ++k) {
      std::vector<uint32_t> mine;
      for (uint32_t i = 0; i < m_.size(); ++i)
        if (m_.ops[i].kind == OpKind::Mul && m_.ops[i].binding.unit == k) mine.push_back(i);
      int wa = 2, wb = 2;
      for (uint32_t i : mine) {
        wa = std::max(wa, width(m_.ops[i].a));
        wb = std::max(wb, width(m_.ops[i].b));
      }
      auto mux = [&](bool first, int w) {
        std::string e;
        for (size_t j = 0; j + 1 < mine.size(); ++j) {
          const Op& o = m_.ops[mine[j]];
          e += fmt::format("(state == {}) ? {} : ", state(m_.ops[mine[j]].binding.step),
                           ext(first ? o.a : o.b, w));
        }
        const Op& lastOp = m_.ops[mine.back()];
        return e + ext(first ? lastOp.a : lastOp.b, w);
      };
      body_ += fmt::format("  // DSP {}: {} multiply(s)\n", k, mine.size());
      body_ += fmt::format("  wire signed [{}:0] dsp{}_a = {};\n", wa - 1, k, mux(true, wa));
      body_ += fmt::format("  wire signed [{}:0] dsp{}_b = {};\n", wb - 1, k, mux(false, wb));
      body_ +=
          fmt::format("  wire signed [{}:0] dsp{}_p = dsp{}_a * dsp{}_b;\n", wa + wb - 1, k, k, k);
      for (uint32_t i : mine) {
        int w = width(ValueId{i});
        std::string src = fmt::format("dsp{}_p", k);
        std::string value = w == wa + wb ? src : slice(src, wa + wb, 0, w);
        regs_ += fmt::format("    if (state == {}) {} <= {};\n", state(m_.ops[i].binding.step),
                             names_[i], value);
      }
    }
  }

  /// Bits a signed literal of value v needs.
  static int literalBits(int64_t v) {
    int b = 1;
    while (b < 64 && (v < -(int64_t(1) << (b - 1)) || v > (int64_t(1) << (b - 1)) - 1))
      ++b;
    return b;
  }

  /// "x > k" or "x < k" for signal x of wx bits (two's complement) as logic on its bits, no
  /// carry chain: from the top bit down, x is above k where it first has a 1 that k has not
  /// (below: a 0 where k has a 1). Nested from the bottom: gt(i) = k_i ? x_i & gt(i-1) :
  /// x_i | gt(i-1), the sign bit taken inverted. A few LUT levels, for a path that starts at
  /// a port and has no stage before it.
  static std::string compareLogic(const std::string& x, int wx, char relation, int64_t k) {
    int64_t lo = -(int64_t(1) << (wx - 1)), hi = (int64_t(1) << (wx - 1)) - 1;
    if (relation == '>' ? k >= hi : k <= lo) return "1'b0";
    if (relation == '>' ? k < lo : k > hi) return "1'b1";
    uint64_t ku = static_cast<uint64_t>(k - lo); // offset binary: the order of unsigned codes
    std::string acc;                             // empty: false so far
    for (int b = 0; b < wx; ++b) {
      bool kb = (ku >> b) & 1;
      bool wanted = relation == '>' ? !kb : kb; // x's bit that puts it beyond k here
      std::string bit = fmt::format("{}[{}]", x, b);
      bool inverted = (b == wx - 1) != (relation == '<'); // offset binary's top bit, then "<"
      std::string lit = inverted ? "~" + bit : bit;
      if (wanted)
        acc = acc.empty() ? lit : fmt::format("({} | {})", lit, acc);
      else
        acc = acc.empty() ? std::string{} : fmt::format("({} & {})", lit, acc);
    }
    return acc.empty() ? "1'b0" : acc;
  }

  /// "v > k" or "v < k", signed, at a width holding v and k ($signed: a sign extension is a
  /// concatenation, which Verilog treats as unsigned).
  std::string compare(ValueId v, char relation, int64_t k) {
    int wc = std::max(width(v), literalBits(k));
    std::string a = wc == width(v) ? names_[v.index] : fmt::format("$signed({})", ext(v, wc));
    return fmt::format("{} {} {}", a, relation, literal(wc, k));
  }

  /// A compare registered a stage early: the flag registers it needs (name, expression) and
  /// the expression on them that is the compare's result.
  struct EarlyCompare {
    std::vector<std::pair<std::string, std::string>> flags;
    std::string result;
  };

  /// "x > k" or "x < k" for signal x of wx bits, as flags named after `flag`. Split (a sat's
  /// split-compares, for a k within x's width): at half its width, x = xh 2^h + xl: x > k iff
  /// xh > kh, or xh == kh and the unsigned xl > kl (likewise <), so two carry chains of half
  /// the length run side by side and one LUT level in the next stage joins them.
  EarlyCompare earlyCompare(const std::string& x, int wx, char relation, int64_t k,
                            const std::string& flag, bool split) {
    int wc = std::max(wx, literalBits(k));
    if (wc > wx || !split) {
      std::string xs =
          wc == wx ? x : fmt::format("$signed({{{{{}{{{}[{}]}}}}, {}}})", wc - wx, x, wx - 1, x);
      return {{{flag, fmt::format("{} {} {}", xs, relation, literal(wc, k))}}, flag};
    }
    int h = wx / 2;
    int64_t kh = k >> h, kl = k & ((int64_t(1) << h) - 1);
    std::string high = fmt::format("$signed({}[{}:{}])", x, wx - 1, h),
                low = fmt::format("{}[{}:0]", x, h - 1);
    EarlyCompare c{{{flag + "_h", fmt::format("{} {} {}", high, relation, literal(wx - h, kh))}},
                   flag + "_h"};
    // xl < 0 and xl > 2^h - 1 never hold: then the high half decides alone.
    if ((relation == '<' && kl == 0) || (relation == '>' && kl == (int64_t(1) << h) - 1)) return c;
    c.flags.push_back({flag + "_e", fmt::format("{} == {}", high, literal(wx - h, kh))});
    c.flags.push_back({flag + "_l", fmt::format("{} {} {}'d{}", low, relation, h, kl)});
    c.result = fmt::format("({0}_h | {0}_e & {0}_l)", flag);
    return c;
  }

  /// An early-compares sat's two compares ("above hi", "below lo") on what its operand's
  /// register loads (the trunc's operand, the bounds moved through the rounding), so they are
  /// registered beside it.
  std::pair<EarlyCompare, EarlyCompare> earlyCompares(const Op& sat, const std::string& name) {
    std::optional<EarlyBounds> bounds = earlyCompareBounds(m_, sat);
    SHIFTLAW_ASSERT(bounds.has_value(), "early compares the verifier let through without bounds");
    ValueId x = op(sat.a).a;
    bool split = sat.flags.splitCompares;
    return {earlyCompare(names_[x.index], width(x), '>', bounds->above, name + "_hi", split),
            earlyCompare(names_[x.index], width(x), '<', bounds->below, name + "_lo", split)};
  }

  /// A reg of imm0 = k cycles: a ring buffer in block RAM. Each clock writes the operand at the
  /// shared pointer and reads the word written k - 1 clocks earlier into the (block RAM's own)
  /// output register: the value k clocks late, like k chained registers. 256 words, so that
  /// yosys maps every line to SB_RAM40_4K rather than logic.
  void delayLine(uint32_t i) {
    const Op& o = m_.ops[i];
    constexpr int kPointerBits = 8; // 256 words: kMaxDelayLineCycles
    if (!delayPointer_) {
      delayPointer_ = true;
      decls_ += fmt::format("  // The block-RAM delay lines' shared write pointer (any start).\n"
                            "  reg  [{}:0] delay_wp;\n",
                            kPointerBits - 1);
      regs_ += fmt::format("    delay_wp <= delay_wp + {}'d1;\n", kPointerBits);
    }
    int w = width(ValueId{i});
    decls_ += fmt::format("  reg  signed {}{}_ram [0:{}];  // {} cycles\n", decl(w), names_[i],
                          (1 << kPointerBits) - 1, o.imm0);
    decls_ += fmt::format("  reg  signed {}{};{}\n", decl(w), names_[i], comment(o));
    regs_ += fmt::format("    {}_ram[delay_wp] <= {};\n", names_[i], ext(o.a, w));
    regs_ += fmt::format("    {} <= {}_ram[delay_wp - {}'d{}];\n", names_[i], names_[i],
                         kPointerBits, o.imm0 - 1);
  }

  void reg(uint32_t i, const std::string& expr) {
    const Op& o = m_.ops[i];
    decls_ +=
        fmt::format("  reg  signed {}{};{}\n", decl(width(ValueId{i})), names_[i], comment(o));
    regs_ += fmt::format("    {} <= {};\n", names_[i], expr);
  }
  void wire(uint32_t i, const std::string& expr) {
    const Op& o = m_.ops[i];
    body_ += fmt::format("  wire signed {}{} = {};{}\n", decl(width(ValueId{i})), names_[i], expr,
                         comment(o));
  }
  std::string comment(const Op& o) const {
    return fmt::format("  // fix<{},{}> {}", o.type.width, o.type.frac, opInfo(o.kind).mnemonic);
  }

  void emitOp(uint32_t i) {
    const Op& o = m_.ops[i];
    int w = o.type.width;
    bool registered = m_.stage.pipelined && producesRegister(m_, o);
    auto put = [&](const std::string& expr) { registered ? reg(i, expr) : wire(i, expr); };
    auto alignedOperand = [&](ValueId v) {
      return extShifted(v, o.type.frac - op(v).type.frac, w);
    };
    // An adder's operands, signed (see the file comment).
    auto signedOperand = [&](ValueId v) { return asSigned(alignedOperand(v)); };
    if (shared() &&
        (o.kind == OpKind::Input || o.kind == OpKind::Mul || o.kind == OpKind::Output)) {
      sharedOp(i);
      return;
    }
    switch (o.kind) {
    case OpKind::Input:
      if (!used(i)) { // the law does not read this port: no register, no lint warning
        unused_.push_back(m_.inputs[static_cast<size_t>(o.imm0)].name);
        break;
      }
      if (o.flags.saturatedOnLoad) { // its reader, a sat, is its register
        names_[i] = m_.inputs[static_cast<size_t>(o.imm0)].name;
        break;
      }
      put(m_.inputs[static_cast<size_t>(o.imm0)].name);
      break;
    case OpKind::Const:
      if (!o.flags.inAdders) wire(i, literal(w, o.imm0)); // else a literal in its csigns' adders
      break;
    case OpKind::Add:
    case OpKind::Sub: {
      bool sub = o.kind == OpKind::Sub;
      if (o.flags.fusedCSign) {
        // x + csign(t, s) adds t, or -t = ~t + 1 when s < 0; x - csign(t, s) the other way
        // round. One carry chain: t's bits XOR the direction, which also is the carry in (on
        // iCE40 two LCs a bit, against four for two adders and a mux). A constant t is a
        // choice of two constants instead.
        ValueId t = fusedCSignOperand(m_, o), x = t == o.b ? o.a : o.b;
        const Op& c = op(t);
        std::string xs = signedOperand(x), s = signBit(c.b);
        if (op(c.a).kind == OpKind::Const) {
          int64_t k = op(c.a).imm0 * (int64_t(1) << (o.type.frac - op(c.a).type.frac));
          int64_t whenNegative = sub ? k : -k;
          put(fmt::format("{} + ({} ? {} : {})", xs, s, literal(w, whenNegative),
                          literal(w, -whenNegative)));
          break;
        }
        std::string ts = alignedOperand(c.a), flip = sub ? "~" + s : s;
        put(fmt::format("{} + $signed({} ^ {{{}{{{}}}}}) + $signed({{{}'d0, {}}})", xs, ts, w, flip,
                        w - 1, flip));
        break;
      }
      put(fmt::format("{} {} {}", signedOperand(o.a), sub ? '-' : '+', signedOperand(o.b)));
      break;
    }
    case OpKind::Neg:
      put(fmt::format("-{}", ext(o.a, w)));
      break;
    case OpKind::CSign:
      if (!o.flags.inAdders) // else every reader steers its own adder by the select
        put(fmt::format("{} ? -{} : {}", signBit(o.b), ext(o.a, w), ext(o.a, w)));
      break;
    case OpKind::Mul:
      if (o.binding.portA > 0) { // split-wide-products bound it to narrower DSP ports
        MulSplit split = planMulSplit(width(o.a), width(o.b), o.binding.portA, o.binding.portB);
        SHIFTLAW_ASSERT(split.products() > 1, "a split multiply that fits one DSP");
        if (registered && split.products() == 2)
          chainedSplitMul(i, split);
        else
          splitMul(i, split, registered);
        break;
      }
      if (o.flags.bFirst)
        put(fmt::format("{} * {}", names_[o.b.index], names_[o.a.index]));
      else
        put(fmt::format("{} * {}", names_[o.a.index], names_[o.b.index]));
      break;
    case OpKind::Shift:
      // Same bits, another binary point: no signal of its own when the widths agree.
      if (width(o.a) == w)
        names_[i] = names_[o.a.index];
      else
        put(ext(o.a, w));
      break;
    case OpKind::Reg:
      if (o.imm0 >= 2) {
        delayLine(i);
        break;
      }
      put(ext(o.a, w));
      break;
    case OpKind::Trunc: {
      int d = op(o.a).type.frac - static_cast<int>(o.imm0);
      if (d < 0) {
        put(extShifted(o.a, -d, w));
        break;
      }
      if (o.imm1 == 0) {
        put(slice(names_[o.a.index], width(o.a), d, w));
        break;
      }
      // Offset rounding: one constant add, then drop d bits.
      int offBits = static_cast<int>(std::ceil(std::log2(static_cast<double>(o.imm1) + 1))) + 1;
      int ws = std::max(width(o.a), offBits) + 1;
      std::string sum = names_[i] + "_sum";
      body_ += fmt::format("  wire signed {}{} = {} + {};\n", decl(ws), sum, ext(o.a, ws),
                           literal(ws, o.imm1));
      put(slice(sum, ws, d, w));
      break;
    }
    case OpKind::Sat: {
      std::string value = ext(o.a, w);
      if (op(o.a).flags.saturatedOnLoad) {
        // The input's register, loading the port saturated: the compares sit in front of it
        // (on iCE40 they drive the FFs' set/reset) as plain logic on the port's bits, where
        // the port's own register would be.
        const std::string& port = names_[o.a.index];
        std::string above = names_[i] + "_above", below = names_[i] + "_below";
        body_ += fmt::format("  wire {} = {};  // {} > hi\n", above,
                             compareLogic(port, width(o.a), '>', o.imm1), port);
        body_ += fmt::format("  wire {} = {};  // {} < lo\n", below,
                             compareLogic(port, width(o.a), '<', o.imm0), port);
        reg(i, fmt::format("{} ? {} : {} ? {} : {}", above, literal(w, o.imm1), below,
                           literal(w, o.imm0), value));
        break;
      }
      if (o.flags.earlyCompares) {
        // The compares ran a stage early, beside the operand's own register: this stage is a
        // mux (on iCE40 the FFs' set/reset), not a carry chain in front of one.
        auto [above, below] = earlyCompares(o, names_[i]);
        for (const EarlyCompare* side : {&above, &below})
          for (const auto& [flag, expr] : side->flags) {
            decls_ += fmt::format("  reg  {};  // {}, compared a stage early\n", flag, names_[i]);
            regs_ += fmt::format("    {} <= {};\n", flag, expr);
          }
        put(fmt::format("{} ? {} : {} ? {} : {}", above.result, literal(w, o.imm1), below.result,
                        literal(w, o.imm0), value));
        break;
      }
      put(fmt::format("({}) ? {} : ({}) ? {} : {}", compare(o.a, '>', o.imm1), literal(w, o.imm1),
                      compare(o.a, '<', o.imm0), literal(w, o.imm0), value));
      break;
    }
    case OpKind::Lookup: {
      size_t t = static_cast<size_t>(o.imm0);
      std::string addr =
          lowBitsOf(o.a, m_.tables[t].indexFrac - op(o.a).type.frac, m_.tables[t].addrBits);
      std::string read = fmt::format("sl_rom{}[{}]", t, addr);
      put(romWidth_[t] == w ? read : fmt::format("{}[{}:0]", read, w - 1));
      break;
    }
    case OpKind::LowBits: {
      int k = static_cast<int>(o.imm0);
      put(fmt::format("$signed({{{}'d0, {}}})", w - k,
                      lowBitsOf(o.a, o.type.frac - op(o.a).type.frac, k)));
      break;
    }
    case OpKind::Approx:
      // A label on its implementation (b); its argument (a) is for the error analysis.
      if (width(o.b) == w)
        names_[i] = names_[o.b.index];
      else
        put(ext(o.b, w));
      break;
    case OpKind::CMul:
      SHIFTLAW_ASSERT(false, "cmul reached the Verilog backend");
    case OpKind::Output:
      body_ += fmt::format("  assign {} = {};\n", m_.outputs[static_cast<size_t>(o.imm0)].name,
                           ext(o.a, m_.outputs[static_cast<size_t>(o.imm0)].format.width));
      break;
    }
  }

  /// A pipelined product cut into a low and a top piece of one operand (y = yt 2^c + yl):
  /// x * yl registers first; a cycle later, from registered operands, x * yt adds the low
  /// product's bits above the cut, which gives the product's bits from c up exactly:
  /// (x y) >> c = x yt + ((x yl) >> c). That sum fits a DSP's post-adder (SB_MAC16's
  /// accumulator, the DSP48's C port), and the operands' registers its input registers, where
  /// the flat sum of shifted partial products is a fabric adder as wide as the product.
  void chainedSplitMul(uint32_t i, const MulSplit& split) {
    const Op& o = m_.ops[i];
    bool cutA = split.a.size() == 2;
    ValueId whole = cutA ? o.b : o.a, cut = cutA ? o.a : o.b;
    const std::vector<MulPiece>& pieces = cutA ? split.a : split.b;
    const MulPiece &low = pieces[0], &top = pieces[1];
    SHIFTLAW_ASSERT(low.lo == 0 && !low.isTop && top.isTop &&
                        (cutA ? split.b : split.a).size() == 1,
                    "a two-product split is a low and a top piece of one operand");
    const std::string &n = names_[i], &x = names_[whole.index], &y = names_[cut.index];
    int w = width(ValueId{i}), c = top.lo, wx = width(whole);
    int wLow = wx + low.width + 1;
    // keep: yosys 0.23's ice40_dsp may take this register as the top product's C/D input
    // register and then as the low product's output register too, which leaves the top
    // product's addend undriven (x); verify --netlist found it. Kept, it is the low DSP's alone.
    decls_ += fmt::format("  (* keep *) reg  signed {}{}_lo;  // partial product, below the cut\n",
                          decl(wLow), n);
    regs_ += fmt::format("    {}_lo <= {} * $signed({{1'b0, {}[{}:0]}});\n", n, x, y, c - 1);
    decls_ += fmt::format("  reg  signed {}{}_x;  // the operands of the top product, a cycle on\n",
                          decl(wx), n);
    decls_ += fmt::format("  reg  signed {}{}_yt;\n", decl(top.width), n);
    regs_ += fmt::format("    {}_x <= {};\n", n, x);
    regs_ += top.width == 1 ? fmt::format("    {}_yt <= {}[{}];\n", n, y, c)
                            : fmt::format("    {}_yt <= {}[{}:{}];\n", n, y, c + top.width - 1, c);
    decls_ +=
        fmt::format("  reg  signed {}{}_hi;  // the product from bit {} up\n", decl(w - c), n, c);
    std::string above = fmt::format("{}_lo[{}:{}]", n, wLow - 1, c); // (x yl) >> c
    if (int extend = w - wLow; extend > 0)
      above = fmt::format("{{{{{}{{{}_lo[{}]}}}}, {}}}", extend, n, wLow - 1, above);
    regs_ += fmt::format("    {0}_hi <= {0}_x * {0}_yt + $signed({1});\n", n, above);
    decls_ += fmt::format("  reg  {}{}_lo_d;\n", decl(c), n);
    regs_ += c == 1 ? fmt::format("    {0}_lo_d <= {0}_lo[0];\n", n)
                    : fmt::format("    {0}_lo_d <= {0}_lo[{1}:0];\n", n, c - 1);
    decls_ += fmt::format("  wire signed {}{} = {{{}_hi, {}_lo_d}};{}  (2 partial products)\n",
                          decl(w), n, n, n, comment(o));
  }

  /// A product wider than the DSP ports: one port-sized product per pair of operand pieces
  /// (registered where the product would be), then their shifted sum, exact at wa + wb bits.
  void splitMul(uint32_t i, const MulSplit& split, bool registered) {
    const Op& o = m_.ops[i];
    auto piece = [&](ValueId v, const MulPiece& p) {
      const std::string& n = names_[v.index];
      int top = p.lo + p.width - 1;
      std::string bits =
          p.width == 1 ? fmt::format("{}[{}]", n, p.lo) : fmt::format("{}[{}:{}]", n, top, p.lo);
      if (!p.isTop) return fmt::format("$signed({{1'b0, {}}})", bits);
      return p.lo == 0 ? n : fmt::format("$signed({})", bits);
    };
    int w = width(ValueId{i});
    std::vector<std::string> terms;
    for (size_t ia = 0; ia < split.a.size(); ++ia)
      for (size_t ib = 0; ib < split.b.size(); ++ib) {
        const MulPiece &pa = split.a[ia], &pb = split.b[ib];
        int wp = pa.width + !pa.isTop + pb.width + !pb.isTop;
        std::string pp = fmt::format("{}_pp{}{}", names_[i], ia, ib);
        std::string expr = fmt::format("{} * {}", piece(o.a, pa), piece(o.b, pb));
        if (registered) {
          decls_ += fmt::format("  reg  signed {}{};  // partial product\n", decl(wp), pp);
          regs_ += fmt::format("    {} <= {};\n", pp, expr);
        } else {
          body_ +=
              fmt::format("  wire signed {}{} = {};  // partial product\n", decl(wp), pp, expr);
        }
        // Sign-extend to w - shift bits, then the shift's zeros: exactly w bits.
        int shift = pa.lo + pb.lo, keep = w - shift;
        std::string ext =
            keep == wp ? pp : fmt::format("{{{{{}{{{}[{}]}}}}, {}}}", keep - wp, pp, wp - 1, pp);
        terms.push_back(shift == 0 ? ext : fmt::format("{{{}, {}'d0}}", ext, shift));
      }
    // Pipelined, the sum has a register of its own (pipeline gives a split multiply two
    // levels): chained into the adder that reads it, yosys would merge the two into one slow
    // multi-operand sum.
    if (registered) {
      decls_ += fmt::format("  reg  signed {}{};{}  ({} partial products)\n", decl(w), names_[i],
                            comment(o), split.products());
      regs_ += fmt::format("    {} <= {};\n", names_[i], fmt::join(terms, " + "));
    } else {
      body_ += fmt::format("  wire signed {}{} = {};{}  ({} partial products)\n", decl(w),
                           names_[i], fmt::join(terms, " + "), comment(o), split.products());
    }
  }

  /// Inputs register on acceptance, products when their step runs, outputs at the last state.
  void sharedOp(uint32_t i) {
    const Op& o = m_.ops[i];
    if (o.kind == OpKind::Input && !used(i)) {
      unused_.push_back(m_.inputs[static_cast<size_t>(o.imm0)].name);
      return;
    }
    if (o.kind == OpKind::Input) {
      decls_ += fmt::format("  reg  signed {}{};{}\n", decl(o.type.width), names_[i], comment(o));
      regs_ += fmt::format("    if (in_valid && in_ready) {} <= {};\n", names_[i],
                           m_.inputs[static_cast<size_t>(o.imm0)].name);
    } else if (o.kind == OpKind::Mul) {
      decls_ +=
          fmt::format("  reg  signed {}{};{}\n", decl(width(ValueId{i})), names_[i], comment(o));
    } else {
      const Port& p = m_.outputs[static_cast<size_t>(o.imm0)];
      const std::string& r = names_[i]; // p_r, from prepareNames
      decls_ += fmt::format("  reg  signed {}{};  // output register\n", decl(p.format.width), r);
      regs_ += fmt::format("    if (state == {}) {} <= {};\n", state(m_.dspSteps() + 1), r,
                           ext(o.a, p.format.width));
      body_ += fmt::format("  assign {} = {};\n", p.name, r);
    }
  }

  const Module& m_;
  std::vector<std::string> names_; ///< a copy: shifts alias their operand's name
  const HeaderInfo& h_;
  std::string head_, decls_, body_, regs_;
  std::vector<std::string> unused_;
  std::vector<bool> signOnly_; ///< values read only for their sign bit, already marked
  std::vector<int> romWidth_;  ///< each table's declared width
  bool delayPointer_ = false;  ///< the delay lines' write pointer is declared
};

} // namespace

std::string emitVerilog(const Module& m, const std::vector<std::string>& names,
                        const HeaderInfo& header) {
  return VerilogEmitter(m, names, header).run();
}

} // namespace shiftlaw::backend
