#include "sim/rtl/spi_frame.h"

namespace shiftlaw::sim {

SpiFrame spiFrame(const std::vector<runtime::PortFormat>& inputs,
                  const std::vector<runtime::PortFormat>& outputs, int latency, int interval) {
  SpiFrame f;
  auto place = [](const std::vector<runtime::PortFormat>& ports, int at,
                  std::vector<SpiField>& fields) {
    for (const auto& p : ports) {
      SpiField field{p.name, p.width, (p.width + 7) / 8, at};
      at += field.bytes;
      fields.push_back(field);
    }
    return at;
  };
  f.inBytes = place(inputs, 0, f.inputs);
  // In core cycles from the sampling edge of the last input bit: the peripheral sees it by
  // cycle 3 and presents the frame, the core accepts it within interval - 1 more, and the
  // result is registered by cycle latency + interval + 3. The status byte loads on the falling
  // edge half an sclk period after the last gap bit, seen at 8 gap R + R / 2 + 2 at the
  // earliest (R = kMinClocksPerSclk). The result must be in strictly before.
  const int r = kMinClocksPerSclk, resultBy = latency + interval + 3;
  f.gapBytes = 1;
  while (8 * f.gapBytes * r + r / 2 + 2 <= resultBy)
    ++f.gapBytes;
  f.statusByte = f.inBytes + f.gapBytes;
  int end = place(outputs, f.statusByte + 1, f.outputs);
  f.outBytes = end - f.statusByte - 1;
  return f;
}

} // namespace shiftlaw::sim
