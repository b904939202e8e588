// The serial wrapper: all inputs arrive through one shift register, all outputs leave through
// another, both clocked by clk. Pins: clk, rst, sin, shift, load (present the input register to
// the core, one in_valid pulse), sout, done (out_valid, registered). The Verilog is
// rtl_templates/serial_wrapper.v.in; this file computes its placeholders from the ports.
#include "synth/synthesize.h"

#include "sim/rtl/rtl_template.h"
#include "support/diagnostics.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace shiftlaw::synth {

std::string serialWrapper(const std::string& top, const std::string& core,
                          const std::string& reportJson) {
  nlohmann::json r = nlohmann::json::parse(reportJson);
  int inBits = 0, outBits = 0;
  for (const auto& p : r["inputs"])
    inBits += p["width"].get<int>();
  for (const auto& p : r["outputs"])
    outBits += p["width"].get<int>();
  // Input i takes the next width bits of the input register, the first input the lowest.
  std::string inPorts, outWires, outPorts, concat;
  int at = 0;
  for (const auto& p : r["inputs"]) {
    int w = p["width"];
    inPorts +=
        fmt::format("    .{}(in_sr[{}:{}]),\n", p["name"].get<std::string>(), at + w - 1, at);
    at += w;
  }
  // The first output leaves first (the most significant end of the output register).
  for (const auto& p : r["outputs"]) {
    std::string name = p["name"];
    outWires += fmt::format("  wire signed [{}:0] core_{};\n", p["width"].get<int>() - 1, name);
    outPorts += fmt::format("    .{0}(core_{0}),\n", name);
    concat += (concat.empty() ? "core_" : ", core_") + name;
  }
  return sim::instantiate("serial_wrapper.v.in", {{"TOP", top},
                                                  {"WRAPPER", core + "_serial"},
                                                  {"CORE", core},
                                                  {"IN_BITS", std::to_string(inBits)},
                                                  {"OUT_BITS", std::to_string(outBits)},
                                                  {"IN_MSB", std::to_string(inBits - 1)},
                                                  {"OUT_MSB", std::to_string(outBits - 1)},
                                                  {"IN_SHIFT_MSB", std::to_string(inBits - 2)},
                                                  {"OUT_SHIFT_MSB", std::to_string(outBits - 2)},
                                                  {"OUT_WIRES", outWires},
                                                  {"IN_PORTS", inPorts},
                                                  {"OUT_PORTS", outPorts},
                                                  {"OUT_CONCAT", "{" + concat + "}"}});
}

std::string serialPins(const TargetCaps& target) {
  SHIFTLAW_ASSERT(!target.serialPins.empty(), "serial pins of a target synth does not place");
  return sim::instantiate(target.serialPins, {});
}

} // namespace shiftlaw::synth
