#include "runtime/tape.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <stdexcept>

namespace shiftlaw::runtime {

namespace {
// Left shift through unsigned arithmetic: defined for negative values; the compiler proved the
// result fits.
inline int64_t shl(int64_t x, unsigned s) {
  return static_cast<int64_t>(static_cast<uint64_t>(x) << s);
}
inline int64_t floorShift(int64_t x, unsigned s) {
  return x >> s;
} // arithmetic in C++20
} // namespace

void Tape::run(const int64_t* in, int64_t* out, int64_t* s) const {
  for (const TapeInstr& i : code) {
    switch (i.op) {
    case TapeOp::Input:
      s[i.dst] = in[i.imm0];
      break;
    case TapeOp::Const:
      s[i.dst] = i.imm0;
      break;
    case TapeOp::Add:
      s[i.dst] = shl(s[i.a], i.sa) + shl(s[i.b], i.sb);
      break;
    case TapeOp::Sub:
      s[i.dst] = shl(s[i.a], i.sa) - shl(s[i.b], i.sb);
      break;
    case TapeOp::Neg:
      s[i.dst] = -s[i.a];
      break;
    case TapeOp::Mul:
      s[i.dst] = s[i.a] * s[i.b];
      break;
    case TapeOp::Trunc:
      s[i.dst] = i.imm0 >= 0 ? floorShift(s[i.a] + i.imm1, static_cast<unsigned>(i.imm0))
                             : shl(s[i.a], static_cast<unsigned>(-i.imm0));
      break;
    case TapeOp::Sat:
      s[i.dst] = std::clamp(s[i.a], i.imm0, i.imm1);
      break;
    case TapeOp::MulShr:
      s[i.dst] = floorShift(s[i.a] * s[i.b], static_cast<unsigned>(i.imm0));
      break;
    case TapeOp::AddImm:
      s[i.dst] = shl(s[i.a], i.sa) + i.imm0;
      break;
    case TapeOp::RSubImm:
      s[i.dst] = i.imm0 - shl(s[i.a], i.sa);
      break;
    case TapeOp::InputSat:
      s[i.dst] = std::clamp(in[i.b], i.imm0, i.imm1);
      break;
    case TapeOp::Lookup:
      s[i.dst] =
          tables[static_cast<size_t>(i.imm0)][static_cast<size_t>(shl(s[i.a], i.sa) & i.imm1)];
      break;
    case TapeOp::LowBits:
      s[i.dst] = shl(s[i.a], i.sa) & i.imm0;
      break;
    case TapeOp::CSign:
      s[i.dst] = s[i.b] < 0 ? -s[i.a] : s[i.a];
      break;
    }
  }
  for (size_t k = 0; k < outputSlots.size(); ++k)
    out[k] = s[outputSlots[k]];
}

namespace {
const char* kOpNames[] = {"input",   "const",    "add",    "sub",     "neg",
                          "mul",     "trunc",    "sat",    "mulshr",  "addimm",
                          "rsubimm", "inputsat", "lookup", "lowbits", "csign"};

nlohmann::json portJson(const PortFormat& p) {
  return {{"name", p.name}, {"width", p.width}, {"frac", p.frac}, {"lo", p.lo},
          {"hi", p.hi},     {"qlo", p.qlo},     {"qhi", p.qhi}};
}
PortFormat portFrom(const nlohmann::json& j) {
  PortFormat p;
  p.name = j.at("name").get<std::string>();
  p.width = j.at("width").get<int>();
  p.frac = j.at("frac").get<int>();
  p.lo = j.at("lo").get<double>();
  p.hi = j.at("hi").get<double>();
  p.qlo = j.at("qlo").get<int64_t>();
  p.qhi = j.at("qhi").get<int64_t>();
  if (p.width < 1 || p.width > 64 || p.qlo > p.qhi) throw std::runtime_error("bad port format");
  return p;
}
} // namespace

std::string tapeToJson(const Tape& tape) {
  nlohmann::json j;
  j["format"] = "shiftlaw-tape";
  j["version"] = 1;
  for (const auto& p : tape.inputs)
    j["inputs"].push_back(portJson(p));
  for (const auto& p : tape.outputs)
    j["outputs"].push_back(portJson(p));
  j["slots"] = tape.numSlots;
  j["output_slots"] = tape.outputSlots;
  nlohmann::json code = nlohmann::json::array();
  for (const auto& i : tape.code)
    code.push_back({kOpNames[static_cast<int>(i.op)], i.dst, i.a, i.b, i.sa, i.sb, i.imm0, i.imm1});
  j["code"] = code;
  if (!tape.tables.empty()) j["tables"] = tape.tables;
  return j.dump(1) + "\n";
}

Tape tapeFromJson(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text); // throws on malformed JSON
  if (j.value("format", "") != "shiftlaw-tape" || j.value("version", 0) != 1)
    throw std::runtime_error("not a shiftlaw-tape version 1 document");
  Tape t;
  for (const auto& p : j.at("inputs"))
    t.inputs.push_back(portFrom(p));
  for (const auto& p : j.at("outputs"))
    t.outputs.push_back(portFrom(p));
  t.numSlots = j.at("slots").get<uint32_t>();
  t.outputSlots = j.at("output_slots").get<std::vector<uint32_t>>();
  if (j.contains("tables")) t.tables = j.at("tables").get<std::vector<std::vector<int64_t>>>();
  for (const auto& table : t.tables)
    if (table.empty() || (table.size() & (table.size() - 1)) != 0)
      throw std::runtime_error("a tape table's size is not a power of two");
  for (const auto& row : j.at("code")) {
    TapeInstr i;
    std::string name = row.at(0).get<std::string>();
    auto it = std::find(std::begin(kOpNames), std::end(kOpNames), name);
    if (it == std::end(kOpNames)) throw std::runtime_error("unknown tape op '" + name + "'");
    i.op = static_cast<TapeOp>(it - std::begin(kOpNames));
    i.dst = row.at(1);
    i.a = row.at(2);
    i.b = row.at(3);
    i.sa = row.at(4);
    i.sb = row.at(5);
    i.imm0 = row.at(6);
    i.imm1 = row.at(7);
    if (i.dst >= t.numSlots || i.a >= t.numSlots ||
        (i.op != TapeOp::InputSat && i.b >= t.numSlots) || i.sa > 63 || i.sb > 63)
      throw std::runtime_error("tape instruction out of range");
    if (i.op == TapeOp::Input && (i.imm0 < 0 || static_cast<size_t>(i.imm0) >= t.inputs.size()))
      throw std::runtime_error("tape input index out of range");
    if (i.op == TapeOp::InputSat && i.b >= t.inputs.size())
      throw std::runtime_error("tape input index out of range");
    if ((i.op == TapeOp::Trunc && (i.imm0 > 63 || i.imm0 < -63)) ||
        (i.op == TapeOp::MulShr && (i.imm0 < 0 || i.imm0 > 63)))
      throw std::runtime_error("tape shift out of range");
    if (i.op == TapeOp::Lookup &&
        (i.imm0 < 0 || static_cast<size_t>(i.imm0) >= t.tables.size() ||
         static_cast<uint64_t>(i.imm1) + 1 != t.tables[static_cast<size_t>(i.imm0)].size()))
      throw std::runtime_error("tape lookup of a missing table or with the wrong mask");
    if (i.op == TapeOp::LowBits && (i.imm0 < 0 || (i.imm0 & (i.imm0 + 1)) != 0))
      throw std::runtime_error("tape lowbits mask is not 2^k - 1");
    t.code.push_back(i);
  }
  if (t.outputSlots.size() != t.outputs.size()) throw std::runtime_error("output count mismatch");
  for (uint32_t s : t.outputSlots)
    if (s >= t.numSlots) throw std::runtime_error("output slot out of range");
  return t;
}

} // namespace shiftlaw::runtime
