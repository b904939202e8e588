// The SPI wrapper: rtl_templates/spi_wrapper.v.in around a compiled core, with the frame of
// sim/rtl/spi_frame.h. This file computes its placeholders.
#include "sim/rtl/spi_wrapper.h"

#include "sim/rtl/rtl_template.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::sim {

namespace {

/// The `bits`-bit signal `name` sign-extended to `bytes` whole bytes.
std::string signExtended(const std::string& name, int bits, int bytes) {
  int pad = 8 * bytes - bits;
  if (pad == 0) return name;
  return fmt::format("{{{{{}{{{}[{}]}}}}, {}}}", pad, name, bits - 1, name);
}

std::string fieldDoc(const char* what, const sim::SpiField& f) {
  std::string bytes = f.bytes == 1 ? fmt::format("byte {}", f.offset)
                                   : fmt::format("bytes {}..{}", f.offset, f.offset + f.bytes - 1);
  return fmt::format("//   {:<13} {} {} ({} bits, sign-extended)\n", bytes, what, f.name, f.width);
}

} // namespace

std::string spiWrapper(const std::string& top, const std::string& core, const DesignFiles& design) {
  SpiFrame frame = spiFrameOf(design);
  const auto& outs = design.tape.outputs;
  int frameBits = 8 * frame.inBytes;
  std::string doc, inPorts, outWires, outPorts, unused;
  std::vector<std::string> result, dropped, flags;
  for (const auto& f : frame.inputs) {
    doc += fieldDoc("in ", f);
    // Byte 0 arrives first, so it ends up at the top of the frame register.
    int lsb = frameBits - 8 * (f.offset + f.bytes);
    inPorts += fmt::format("      .{}(frame[{}:{}]),\n", f.name, lsb + f.width - 1, lsb);
    if (f.bytes * 8 > f.width)
      dropped.push_back(f.bytes * 8 - f.width == 1
                            ? fmt::format("frame[{}]", lsb + 8 * f.bytes - 1)
                            : fmt::format("frame[{}:{}]", lsb + 8 * f.bytes - 1, lsb + f.width));
  }
  if (frame.gapBytes > 0)
    doc += fmt::format("//   {:<13} (ignored: the core computes)\n",
                       frame.gapBytes == 1
                           ? fmt::format("byte {}", frame.inBytes)
                           : fmt::format("bytes {}..{}", frame.inBytes, frame.statusByte - 1));
  doc += fmt::format("//   {:<13} out status: 7 fresh, 6..4 sequence, 3..0 saturated\n",
                     fmt::format("byte {}", frame.statusByte));
  for (size_t k = 0; k < frame.outputs.size(); ++k) {
    const auto& f = frame.outputs[k];
    doc += fieldDoc("out", f);
    std::string wire = "core_" + f.name;
    outWires += fmt::format("  wire signed [{}:0] {};\n", f.width - 1, wire);
    outPorts += fmt::format(",\n      .{}({})", f.name, wire);
    result.push_back(signExtended(wire, f.width, f.bytes));
    flags.push_back(fmt::format("({0} == {1}) || ({0} == {2})", wire,
                                fmt::format("{}{}'sd{}", outs[k].qhi < 0 ? "-" : "", f.width,
                                            outs[k].qhi < 0 ? -outs[k].qhi : outs[k].qhi),
                                fmt::format("{}{}'sd{}", outs[k].qlo < 0 ? "-" : "", f.width,
                                            outs[k].qlo < 0 ? -outs[k].qlo : outs[k].qlo)));
  }
  // Bits 3..0 of the status byte: outputs 0..2 their own, bit 3 the rest together.
  std::vector<std::string> sat(4, "1'b0");
  for (size_t k = 0; k < flags.size(); ++k) {
    size_t bit = std::min<size_t>(k, 3);
    sat[bit] = sat[bit] == "1'b0" ? "(" + flags[k] + ")" : sat[bit] + " || (" + flags[k] + ")";
  }
  std::string resultBits =
      result.size() == 1 ? result[0] : "{" + fmt::format("{}", fmt::join(result, ", ")) + "}";
  if (!dropped.empty())
    unused =
        fmt::format("  // The inputs' sign-extension bits.\n  wire _unused_ok = &{{1'b0, {}}};\n",
                    fmt::join(dropped, ", "));
  return instantiate("spi_wrapper.v.in", {{"TOP", top},
                                          {"WRAPPER", core + "_spi"},
                                          {"CORE", core},
                                          {"TOTAL_BYTES", std::to_string(frame.totalBytes())},
                                          {"FRAME_DOC", doc},
                                          {"FRAME_MSB", std::to_string(frameBits - 1)},
                                          {"IN_BYTES", std::to_string(frame.inBytes)},
                                          {"GAP_BYTES", std::to_string(frame.gapBytes)},
                                          {"OUT_BYTES", std::to_string(frame.outBytes)},
                                          {"OUT_WIRES", outWires},
                                          {"RESULT", resultBits},
                                          {"SATURATED", fmt::format("{{{}, {}, {}, {}}}", sat[3],
                                                                    sat[2], sat[1], sat[0])},
                                          {"IN_PORTS", inPorts},
                                          {"OUT_PORTS", outPorts},
                                          {"UNUSED", unused}});
}

SpiFrame spiFrameOf(const DesignFiles& design) {
  return spiFrame(design.tape.inputs, design.tape.outputs, design.latency,
                  design.initiationInterval);
}

std::string spiPeripheral() {
  return std::string(sim::rtlTemplate("shiftlaw_spi.v"));
}

} // namespace shiftlaw::sim
