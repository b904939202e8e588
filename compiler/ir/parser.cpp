// The IR text parser: the inverse of print(), line by line.
//
//   module @NAME {
//     port input "x" : fix<16,13> in [-31/10, 1/2]
//     port output "u" : fix<11,8> in [-2, 2]
//     stage const-muls-lowered widths-inferred pipelined
//     table t0 "sin_th_value" addr 2 index-frac 1 = [0, 16384, 23170, 16384]
//     %N = MNEMONIC OPERANDS : fix<W|?,F>  [{binding, flags}]  [// name]
//     output "u" %N
//   }
// Ops are appended verbatim (no hash-consing), so value numbers survive the round trip.
#include "compiler/ir/ir.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <map>

namespace shiftlaw::ir {

namespace {

class IrParser {
public:
  IrParser(const std::string& text, const std::string& name) : file_(name, text) {}

  Module run() {
    uint32_t lines = 1;
    for (char c : file_.text())
      lines += c == '\n';
    bool open = false, closed = false;
    for (line_ = 1; line_ <= lines; ++line_) {
      text_ = std::string(file_.line(line_));
      pos_ = 0;
      skipSpace();
      if (atEnd()) continue;
      if (closed) fail("text after the closing '}'");
      if (!open) {
        keyword("module");
        expectChar('@');
        m_.top = ident();
        expectChar('{');
        open = true;
      } else if (peekChar() == '}') {
        ++pos_;
        closed = true;
      } else if (peekChar() == '%') {
        op();
      } else {
        std::string word = ident();
        if (word == "port")
          portLine();
        else if (word == "stage")
          stageLine();
        else if (word == "output")
          outputLine();
        else if (word == "table")
          tableLine();
        else
          fail(fmt::format("unexpected '{}'", word));
      }
      skipSpace();
      if (!atEnd()) fail("unexpected text at the end of the line");
    }
    if (!closed) userError(&file_, {line_ - 1, 1}, "E-ir", "module is not closed with '}'");
    return std::move(m_);
  }

private:
  [[noreturn]] void fail(const std::string& msg) const {
    userError(&file_, {line_, static_cast<uint32_t>(pos_ + 1)}, "E-ir", msg);
  }
  bool atEnd() const { return pos_ >= text_.size() || text_.compare(pos_, 2, "//") == 0; }
  char peekChar() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void skipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t'))
      ++pos_;
  }
  void expectChar(char c) {
    skipSpace();
    if (peekChar() != c) fail(fmt::format("expected '{}'", c));
    ++pos_;
  }
  bool acceptChar(char c) {
    skipSpace();
    if (peekChar() != c) return false;
    ++pos_;
    return true;
  }
  std::string ident() {
    skipSpace();
    size_t b = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                   text_[pos_] == '_' || text_[pos_] == '-'))
      ++pos_;
    if (b == pos_) fail("expected a word");
    return text_.substr(b, pos_ - b);
  }
  void keyword(const char* k) {
    if (ident() != k) fail(fmt::format("expected '{}'", k));
  }
  /// "k N" if the text goes on with keyword k: N into `into` (which keeps its value otherwise).
  void optionalInteger(const std::string& k, int64_t& into) {
    skipSpace();
    if (text_.compare(pos_, k.size(), k) != 0) return;
    keyword(k.c_str());
    into = integer();
  }
  int64_t integer() {
    skipSpace();
    size_t b = pos_;
    if (peekChar() == '-') ++pos_;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_])))
      ++pos_;
    if (pos_ == b || (pos_ == b + 1 && text_[b] == '-')) fail("expected an integer");
    try {
      return std::stoll(text_.substr(b, pos_ - b));
    } catch (const std::exception&) {
      fail("integer out of range");
    }
  }
  mpq_class rational() {
    skipSpace();
    size_t b = pos_;
    while (pos_ < text_.size() && (std::isdigit(static_cast<unsigned char>(text_[pos_])) ||
                                   text_[pos_] == '-' || text_[pos_] == '/'))
      ++pos_;
    mpq_class q;
    if (pos_ == b || q.set_str(text_.substr(b, pos_ - b), 10) != 0 || q.get_den() == 0)
      fail("expected a rational number");
    q.canonicalize();
    return q;
  }
  std::string quoted() {
    expectChar('"');
    size_t e = text_.find('"', pos_);
    if (e == std::string::npos) fail("unterminated name");
    std::string s = text_.substr(pos_, e - pos_);
    pos_ = e + 1;
    return s;
  }
  ValueId value() {
    expectChar('%');
    int64_t v = integer();
    if (v < 0 || static_cast<size_t>(v) >= m_.ops.size())
      fail(fmt::format("%{} is not defined above", v));
    if (m_.ops[static_cast<size_t>(v)].kind == OpKind::Output) fail("an output is not a value");
    return ValueId{static_cast<uint32_t>(v)};
  }
  FixType type() {
    expectChar(':');
    keyword("fix");
    expectChar('<');
    FixType t;
    if (acceptChar('?'))
      t.width = 0;
    else
      t.width = static_cast<int>(integer());
    expectChar(',');
    t.frac = static_cast<int>(integer());
    expectChar('>');
    return t;
  }

  void portLine() {
    std::string dir = ident();
    Port p;
    p.name = quoted();
    FixType t = type();
    p.format = {t.width, t.frac};
    keyword("in");
    expectChar('[');
    p.qlo = rational();
    expectChar(',');
    p.qhi = rational();
    expectChar(']');
    p.lo = toDouble(p.qlo);
    p.hi = toDouble(p.qhi);
    if (dir == "input")
      m_.inputs.push_back(p);
    else if (dir == "output")
      m_.outputs.push_back(p);
    else
      fail("expected 'input' or 'output'");
  }

  void stageLine() {
    while (!atEnd()) {
      std::string flag = ident();
      if (flag == "const-muls-lowered")
        m_.stage.constMulsLowered = true;
      else if (flag == "widths-inferred")
        m_.stage.widthsInferred = true;
      else if (flag == "pipelined")
        m_.stage.pipelined = true;
      else if (flag == "dsp-shared")
        m_.stage.dspShared = true;
      else if (flag == "products-split")
        m_.stage.productsSplit = true;
      else
        fail(fmt::format("unknown stage flag '{}'", flag));
      skipSpace();
    }
  }

  /// table tN "name" addr B = [v0, v1, ...]
  void tableLine() {
    skipSpace();
    if (peekChar() != 't') fail("expected a table number 'tN'");
    ++pos_;
    if (integer() != static_cast<int64_t>(m_.tables.size()))
      fail(fmt::format("expected t{} (tables are numbered in order)", m_.tables.size()));
    RomTable t;
    t.name = quoted();
    keyword("addr");
    int64_t bits = integer();
    if (bits < 1 || bits > 16) fail("a table's address bits must be 1..16");
    t.addrBits = static_cast<int>(bits);
    keyword("index-frac");
    t.indexFrac = static_cast<int>(integer());
    expectChar('=');
    expectChar('[');
    if (!acceptChar(']')) {
      do {
        t.values.push_back(integer());
      } while (acceptChar(','));
      expectChar(']');
    }
    if (t.values.size() != (size_t(1) << t.addrBits))
      fail(fmt::format("table has {} entries; 'addr {}' needs {}", t.values.size(), t.addrBits,
                       size_t(1) << t.addrBits));
    m_.tables.push_back(std::move(t));
  }

  void outputLine() {
    std::string name = quoted();
    size_t port = portIndex(m_.outputs, name);
    Op op{OpKind::Output, value(), {}, static_cast<int64_t>(port), 0, {}, ""};
    m_.ops.push_back(op);
  }

  size_t portIndex(const std::vector<Port>& ports, const std::string& name) {
    for (size_t i = 0; i < ports.size(); ++i)
      if (ports[i].name == name) return i;
    fail(fmt::format("no port named \"{}\"", name));
  }

  void op() {
    expectChar('%');
    int64_t id = integer();
    if (id != static_cast<int64_t>(m_.ops.size()))
      fail(fmt::format("expected %{} (values are numbered in order)", m_.ops.size()));
    expectChar('=');
    std::string mnemonic = ident();
    static const std::map<std::string, OpKind> kinds = [] {
      std::map<std::string, OpKind> k;
#define SHIFTLAW_OP(e, mn, n, s) k[mn] = OpKind::e;
#include "compiler/ir/ops.def"
#undef SHIFTLAW_OP
      return k;
    }();
    auto it = kinds.find(mnemonic);
    if (it == kinds.end() || it->second == OpKind::Output)
      fail(fmt::format("unknown op '{}'", mnemonic));
    Op op{it->second, {}, {}, 0, 0, {}, ""};
    switch (op.kind) {
    case OpKind::Input:
      op.imm0 = static_cast<int64_t>(portIndex(m_.inputs, quoted()));
      break;
    case OpKind::Const:
      op.imm0 = integer();
      break;
    case OpKind::CMul:
      op.a = value();
      expectChar(',');
      op.imm0 = integer();
      expectChar('*');
      expectChar('2');
      expectChar('^');
      op.imm1 = integer();
      break;
    case OpKind::Shift:
      op.a = value();
      expectChar(',');
      op.imm0 = integer();
      break;
    case OpKind::Trunc:
      op.a = value();
      optionalInteger("offset", op.imm1);
      break;
    case OpKind::Reg:
      op.a = value();
      optionalInteger("cycles", op.imm0);
      break;
    case OpKind::Sat:
      op.a = value();
      expectChar(',');
      op.imm0 = integer();
      expectChar(',');
      op.imm1 = integer();
      break;
    case OpKind::Lookup: {
      op.a = value();
      expectChar(',');
      expectChar('t');
      op.imm0 = integer();
      if (op.imm0 < 0 || static_cast<size_t>(op.imm0) >= m_.tables.size())
        fail(fmt::format("no table t{}", op.imm0));
      break;
    }
    case OpKind::LowBits:
      op.a = value();
      expectChar(',');
      op.imm0 = integer();
      break;
    case OpKind::Approx: {
      op.a = value();
      expectChar(',');
      op.b = value();
      expectChar(',');
      std::string fn = ident();
      auto f = functionByName(fn);
      if (!f) fail(fmt::format("unknown function '{}' ({})", fn, functionNameList()));
      op.imm0 = static_cast<int64_t>(*f);
      expectChar(',');
      op.imm1 = integer();
      break;
    }
    default:
      op.a = value();
      if (opInfo(op.kind).numOperands == 2) {
        expectChar(',');
        op.b = value();
      }
    }
    op.type = type();
    if (op.kind == OpKind::Trunc) op.imm0 = op.type.frac;
    if (op.kind == OpKind::Lookup || op.kind == OpKind::LowBits) op.imm1 = op.type.frac;
    if (acceptChar('{')) braces(op);
    skipSpace();
    if (text_.compare(pos_, 2, "//") == 0) {
      pos_ += 2;
      skipSpace();
      op.name = text_.substr(pos_);
      pos_ = text_.size();
      // Names print back verbatim after "// ": a control character (a stray '\r' of a CRLF
      // file, say) would not survive the round trip, and no law name holds one.
      for (char c : op.name)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
          fail("a value's name may not hold control characters");
    }
    m_.ops.push_back(op);
  }

  /// A binding ("step S, dsp U" and/or "split AxB") and flag words ("fused-csign"), up to the
  /// closing brace.
  void braces(Op& op) {
    MulBinding& b = op.binding;
    do {
      std::string key = ident();
      auto flag = std::find_if(flagWords().begin(), flagWords().end(),
                               [&](const auto& w) { return key == w.second; });
      if (flag != flagWords().end()) {
        op.flags.*(flag->first) = true;
      } else if (key == "step") {
        b.step = static_cast<int>(integer());
        expectChar(',');
        keyword("dsp");
        b.unit = static_cast<int>(integer());
      } else if (key == "split") {
        std::string ports = ident(); // "18x18": one word to the lexer
        size_t x = ports.find('x');
        try {
          if (x == std::string::npos) throw std::invalid_argument(ports);
          b.portA = std::stoi(ports.substr(0, x));
          b.portB = std::stoi(ports.substr(x + 1));
        } catch (const std::exception&) {
          fail(fmt::format("expected DSP ports AxB after 'split', not '{}'", ports));
        }
      } else {
        std::vector<std::string> words = {"step", "split"};
        for (const auto& w : flagWords())
          words.push_back(w.second);
        fail(fmt::format("unknown binding or flag '{}' ({})", key, fmt::join(words, ", ")));
      }
    } while (acceptChar(','));
    expectChar('}');
  }

  SourceFile file_;
  Module m_;
  uint32_t line_ = 0;
  std::string text_;
  size_t pos_ = 0;
};

} // namespace

Module parseModule(const std::string& text, const std::string& fileName) {
  return IrParser(text, fileName).run();
}

} // namespace shiftlaw::ir
