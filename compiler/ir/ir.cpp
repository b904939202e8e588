#include "compiler/ir/ir.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::ir {

const OpInfo& opInfo(OpKind k) {
  static const OpInfo table[] = {
#define SHIFTLAW_OP(e, m, n, s) {m, n, s},
#include "compiler/ir/ops.def"
#undef SHIFTLAW_OP
  };
  return table[static_cast<size_t>(k)];
}

const std::vector<std::pair<bool OpFlags::*, const char*>>& flagWords() {
  static const std::vector<std::pair<bool OpFlags::*, const char*>> words = {
      {&OpFlags::fusedCSign, "fused-csign"},
      {&OpFlags::inAdders, "in-adders"},
      {&OpFlags::earlyCompares, "early-compares"},
      {&OpFlags::splitCompares, "split-compares"},
      {&OpFlags::saturatedOnLoad, "saturated-on-load"},
      {&OpFlags::bFirst, "b-first"},
  };
  return words;
}

std::vector<ValueId> Module::outputValues() const {
  std::vector<ValueId> out(outputs.size());
  for (const auto& op : ops)
    if (op.kind == OpKind::Output) out[static_cast<size_t>(op.imm0)] = op.a;
  return out;
}

int Module::dspSteps() const {
  int steps = 0;
  for (const auto& op : ops)
    steps = std::max(steps, op.binding.step);
  return steps;
}

int Module::dspUnits() const {
  int units = 0;
  for (const auto& op : ops)
    units = std::max(units, op.binding.unit + 1);
  return units;
}

bool producesRegister(const Module& m, const Op& op) {
  switch (op.kind) {
  case OpKind::Sat:
    return m.op(op.a).kind != OpKind::Input || m.op(op.a).flags.saturatedOnLoad;
  case OpKind::Input:
    return !op.flags.saturatedOnLoad;
  case OpKind::Add:
  case OpKind::Sub:
  case OpKind::Neg:
  case OpKind::Mul:
  case OpKind::Reg:
  case OpKind::Lookup: // a registered read is what maps a table to block RAM
    return true;
  case OpKind::Trunc:
    return op.imm1 != 0;
  default:
    return false;
  }
}

int signalWidth(const Module& m, ValueId v) {
  const Op& o = m.op(v);
  if (o.kind == OpKind::Mul) return m.op(o.a).type.width + m.op(o.b).type.width;
  return o.type.width;
}

bool isSum(const Module& m, ValueId v) {
  const Op& o = m.op(v);
  return o.kind == OpKind::Add ||
         (o.kind == OpKind::Reg && o.imm0 < 2 && m.op(o.a).kind == OpKind::Add);
}

ValueId fusedCSignOperand(const Module& m, const Op& op) {
  if (op.kind == OpKind::Sub || m.op(op.b).kind == OpKind::CSign) return op.b;
  return op.a;
}

std::optional<EarlyBounds> earlyCompareBounds(const Module& m, const Op& sat) {
  const Op& t = m.op(sat.a);
  if (sat.kind != OpKind::Sat || t.kind != OpKind::Trunc || t.imm1 == 0) return std::nullopt;
  int d = m.op(t.a).type.frac - static_cast<int>(t.imm0);
  if (d < 0 || d > 40) return std::nullopt;
  __int128 scale = __int128(1) << d, c = t.imm1;
  __int128 above = (__int128(sat.imm1) + 1) * scale - c - 1, below = __int128(sat.imm0) * scale - c;
  const __int128 limit = __int128(1) << 62;
  if (above >= limit || above <= -limit || below >= limit || below <= -limit) return std::nullopt;
  return EarlyBounds{static_cast<int64_t>(above), static_cast<int64_t>(below)};
}

Builder::Builder(Module& m) : m_(m) {
  for (uint32_t i = 0; i < m_.ops.size(); ++i) {
    const Op& op = m_.ops[i];
    existing_.emplace(
        Key{op.kind, op.a.index, op.b.index, op.imm0, op.imm1, op.type.frac, op.type.width},
        ValueId{i});
  }
}

size_t Builder::KeyHash::operator()(const Key& k) const {
  size_t h = static_cast<size_t>(k.kind);
  auto mix = [&h](uint64_t v) { h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2); };
  mix(k.a);
  mix(k.b);
  mix(static_cast<uint64_t>(k.imm0));
  mix(static_cast<uint64_t>(k.imm1));
  mix(static_cast<uint64_t>(k.frac));
  mix(static_cast<uint64_t>(k.width));
  return h;
}

ValueId Builder::create(Op op) {
  if (op.kind != OpKind::Input && op.kind != OpKind::Const) op.type.frac = resultFrac(m_, op);
  // Registers are never merged: two delay chains of one value are the same chain anyway, and
  // outputs are sinks.
  bool mergeable = op.kind != OpKind::Output;
  Key key{op.kind, op.a.index, op.b.index, op.imm0, op.imm1, op.type.frac, op.type.width};
  if (mergeable) {
    if (auto it = existing_.find(key); it != existing_.end()) {
      Op& prev = m_.ops[it->second.index];
      if (prev.name.empty()) prev.name = op.name;
      return it->second;
    }
  }
  ValueId id{static_cast<uint32_t>(m_.ops.size())};
  m_.ops.push_back(std::move(op));
  if (mergeable) existing_.emplace(key, id);
  return id;
}

ValueId Builder::input(int port, FixType t, std::string name) {
  return create({OpKind::Input, {}, {}, port, 0, t, std::move(name)});
}
ValueId Builder::constant(int64_t v, int frac, std::string name) {
  return create({OpKind::Const, {}, {}, v, 0, {0, frac}, std::move(name)});
}
ValueId Builder::add(ValueId a, ValueId b, std::string name) {
  // Canonical operand order, so a + b and b + a hash alike.
  if (b.index < a.index) std::swap(a, b);
  return create({OpKind::Add, a, b, 0, 0, {}, std::move(name)});
}
ValueId Builder::sub(ValueId a, ValueId b, std::string name) {
  return create({OpKind::Sub, a, b, 0, 0, {}, std::move(name)});
}
ValueId Builder::neg(ValueId a, std::string name) {
  return create({OpKind::Neg, a, {}, 0, 0, {}, std::move(name)});
}
ValueId Builder::csign(ValueId a, ValueId select, std::string name) {
  return create({OpKind::CSign, a, select, 0, 0, {}, std::move(name)});
}
ValueId Builder::mul(ValueId a, ValueId b, std::string name) {
  if (b.index < a.index) std::swap(a, b);
  return create({OpKind::Mul, a, b, 0, 0, {}, std::move(name)});
}
ValueId Builder::cmul(ValueId a, int64_t mantissa, int exponent, std::string name) {
  return create({OpKind::CMul, a, {}, mantissa, exponent, {}, std::move(name)});
}
ValueId Builder::shift(ValueId a, int k, std::string name) {
  if (k == 0) return a;
  return create({OpKind::Shift, a, {}, k, 0, {}, std::move(name)});
}
ValueId Builder::trunc(ValueId a, int frac, int64_t offset, std::string name) {
  if (frac == op(a).type.frac && offset == 0) return a;
  return create({OpKind::Trunc, a, {}, frac, offset, {0, frac}, std::move(name)});
}
ValueId Builder::sat(ValueId a, int64_t lo, int64_t hi, int width, std::string name) {
  return create({OpKind::Sat, a, {}, lo, hi, {width, op(a).type.frac}, std::move(name)});
}
ValueId Builder::reg(ValueId a, std::string name) {
  Op r{OpKind::Reg, a, {}, 0, 0, op(a).type, std::move(name)};
  ValueId id{static_cast<uint32_t>(m_.ops.size())};
  m_.ops.push_back(std::move(r));
  return id;
}
ValueId Builder::lookup(ValueId index, int table, int frac, std::string name) {
  return create({OpKind::Lookup, index, {}, table, frac, {0, frac}, std::move(name)});
}
ValueId Builder::lowBits(ValueId a, int bits, int frac, std::string name) {
  return create({OpKind::LowBits, a, {}, bits, frac, {0, frac}, std::move(name)});
}
ValueId Builder::approx(ValueId argument, ValueId value, int function, int64_t boundUnits,
                        std::string name) {
  return create({OpKind::Approx, argument, value, function, boundUnits, {}, std::move(name)});
}
void Builder::output(int port, ValueId a) {
  create({OpKind::Output, a, {}, port, 0, {}, ""});
}

int resultFrac(const Module& m, const Op& op) {
  auto fa = [&] { return m.op(op.a).type.frac; };
  switch (op.kind) {
  case OpKind::Input:
  case OpKind::Const:
    return op.type.frac;
  case OpKind::Add:
  case OpKind::Sub:
    return std::max(fa(), m.op(op.b).type.frac);
  case OpKind::Neg:
  case OpKind::CSign:
  case OpKind::Sat:
  case OpKind::Reg:
    return fa();
  case OpKind::Lookup:
  case OpKind::LowBits:
    return static_cast<int>(op.imm1);
  case OpKind::Approx:
    return m.op(op.b).type.frac;
  case OpKind::Mul:
    return fa() + m.op(op.b).type.frac;
  case OpKind::CMul:
    return fa() + static_cast<int>(std::max<int64_t>(0, -op.imm1));
  case OpKind::Shift:
    return fa() - static_cast<int>(op.imm0);
  case OpKind::Trunc:
    return static_cast<int>(op.imm0);
  case OpKind::Output:
    return 0;
  }
  return 0;
}

std::vector<uint32_t> useCounts(const Module& m) {
  std::vector<uint32_t> uses(m.size(), 0);
  for (const auto& op : m.ops) {
    if (op.a.valid()) ++uses[op.a.index];
    if (op.b.valid()) ++uses[op.b.index];
  }
  return uses;
}

std::string print(const Module& m) {
  std::string out = fmt::format("module @{} {{\n", m.top);
  auto port = [&](const char* dir, const Port& p) {
    out += fmt::format("  {} \"{}\" : fix<{},{}> in [{}, {}]\n", dir, p.name, p.format.width,
                       p.format.frac, p.qlo.get_str(), p.qhi.get_str());
  };
  for (const auto& p : m.inputs)
    port("port input", p);
  for (const auto& p : m.outputs)
    port("port output", p);
  std::vector<std::string> flags;
  if (m.stage.constMulsLowered) flags.push_back("const-muls-lowered");
  if (m.stage.widthsInferred) flags.push_back("widths-inferred");
  if (m.stage.pipelined) flags.push_back("pipelined");
  if (m.stage.dspShared) flags.push_back("dsp-shared");
  if (m.stage.productsSplit) flags.push_back("products-split");
  if (!flags.empty()) out += fmt::format("  stage {}\n", fmt::join(flags, " "));
  for (size_t t = 0; t < m.tables.size(); ++t)
    out += fmt::format("  table t{} \"{}\" addr {} index-frac {} = [{}]\n", t, m.tables[t].name,
                       m.tables[t].addrBits, m.tables[t].indexFrac,
                       fmt::join(m.tables[t].values, ", "));
  for (uint32_t i = 0; i < m.ops.size(); ++i) {
    const Op& op = m.ops[i];
    const OpInfo& info = opInfo(op.kind);
    if (op.kind == OpKind::Output) {
      out += fmt::format("  output \"{}\" %{}\n", m.outputs[static_cast<size_t>(op.imm0)].name,
                         op.a.index);
      continue;
    }
    std::string args;
    switch (op.kind) {
    case OpKind::Input:
      args = fmt::format(" \"{}\"", m.inputs[static_cast<size_t>(op.imm0)].name);
      break;
    case OpKind::Const:
      args = fmt::format(" {}", op.imm0);
      break;
    case OpKind::CMul:
      args = fmt::format(" %{}, {}*2^{}", op.a.index, op.imm0, op.imm1);
      break;
    case OpKind::Shift:
      args = fmt::format(" %{}, {}", op.a.index, op.imm0);
      break;
    case OpKind::Trunc:
      args = op.imm1 ? fmt::format(" %{} offset {}", op.a.index, op.imm1)
                     : fmt::format(" %{}", op.a.index);
      break;
    case OpKind::Sat:
      args = fmt::format(" %{}, {}, {}", op.a.index, op.imm0, op.imm1);
      break;
    case OpKind::Reg:
      args = op.imm0 ? fmt::format(" %{} cycles {}", op.a.index, op.imm0)
                     : fmt::format(" %{}", op.a.index);
      break;
    case OpKind::Lookup:
      args = fmt::format(" %{}, t{}", op.a.index, op.imm0);
      break;
    case OpKind::LowBits:
      args = fmt::format(" %{}, {}", op.a.index, op.imm0); // the frac is the type's
      break;
    case OpKind::Approx:
      args = fmt::format(" %{}, %{}, {}, {}", op.a.index, op.b.index,
                         op.imm0 >= 0 && op.imm0 < kNumMathFunctions
                             ? functionName(static_cast<MathFunction>(op.imm0))
                             : "?",
                         op.imm1);
      break;
    default:
      args = info.numOperands == 2 ? fmt::format(" %{}, %{}", op.a.index, op.b.index)
                                   : fmt::format(" %{}", op.a.index);
    }
    std::string type = op.type.width ? fmt::format("fix<{},{}>", op.type.width, op.type.frac)
                                     : fmt::format("fix<?,{}>", op.type.frac);
    std::string line = fmt::format("  %{} = {}{} : {}", i, info.mnemonic, args, type);
    std::vector<std::string> binding;
    if (op.binding.step)
      binding.push_back(fmt::format("step {}, dsp {}", op.binding.step, op.binding.unit));
    if (op.binding.portA)
      binding.push_back(fmt::format("split {}x{}", op.binding.portA, op.binding.portB));
    for (const auto& [flag, word] : flagWords())
      if (op.flags.*flag) binding.push_back(word);
    if (!binding.empty()) line += fmt::format(" {{{}}}", fmt::join(binding, ", "));
    if (!op.name.empty()) line += fmt::format("  // {}", op.name);
    out += line + "\n";
  }
  out += "}\n";
  return out;
}

} // namespace shiftlaw::ir
