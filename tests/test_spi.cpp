// The SPI controller at transaction level (rtl_templates/shiftlaw_spi.v around compiled cores):
// a master model in the Verilator harness (harness/spi_master.h) sends frames at the
// pendulum's and the DelFly's control rates with sclk far slower than the core clock and
// jittered, aborts a frame by raising CS early, completes a frame without reading it, and sends
// frames back to back at the fastest SPI clock, also into a shared-DSP core. Every command read
// from MISO must equal the tape interpreter's, every status byte must say fresh with the next
// sequence number and the right saturation flags. The frames are packed here from the ports'
// widths (sign-extended, whole bytes, MSB first: docs/spi.md), not by the harness's packer.
#include "support/run.h"

#include "sim/rtl/design_dir.h"
#include "sim/rtl/rtl_model.h"
#include "sim/rtl/spi_frame.h"

#include <gtest/gtest.h>

#include <random>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;
namespace sim = shiftlaw::sim;

namespace {

constexpr uint64_t kClockHz = 48'000'000; // SB_HFOSC

/// One compiled design behind its SPI controller, and a master to talk to it.
class SpiBench {
public:
  SpiBench(const std::string& name, const std::string& law, const std::string& flags) {
    fs::path dir = scratchDir("spi-" + name) / "design";
    RunResult c = run(binary() + " compile " + examplePath(law) + " --out " + dir.string() +
                      " --target ice40up5k " + flags);
    EXPECT_EQ(c.status, 0) << c.out;
    design_ = sim::readDesignDir(dir.string());
    lib_ = sim::RtlLibrary::load(dir.string(), false, sim::RtlInterface::Spi);
    model_ = lib_->api().create();
    for (const auto& p : design_.tape.inputs)
      inBytes_ += (p.width + 7) / 8;
    for (const auto& p : design_.tape.outputs)
      outBytes_ += (p.width + 7) / 8;
    gap_ = sim::spiFrame(design_.tape.inputs, design_.tape.outputs, design_.latency,
                         design_.initiationInterval)
               .gapBytes;
  }
  ~SpiBench() {
    if (model_) lib_->api().destroy(model_);
  }

  int frameBytes() const { return inBytes_ + gap_ + 1 + outBytes_; }
  int inputBits() const { return 8 * inBytes_; }
  const shiftlaw::runtime::Tape& tape() const { return design_.tape; }

  /// Random input codes, some beyond the declared range (the core saturates them).
  std::vector<int64_t> randomInputs(std::mt19937_64& rng) const {
    std::vector<int64_t> in;
    for (const auto& p : design_.tape.inputs) {
      int64_t span = p.qhi - p.qlo, lo = std::max(p.qlo - span / 8, -(int64_t(1) << (p.width - 1)));
      int64_t hi = std::min(p.qhi + span / 8, (int64_t(1) << (p.width - 1)) - 1);
      in.push_back(std::uniform_int_distribution<int64_t>(lo, hi)(rng));
    }
    return in;
  }

  /// The transaction's MOSI bytes for `in`.
  std::vector<uint8_t> frame(const std::vector<int64_t>& in) const {
    std::vector<uint8_t> bytes;
    for (size_t i = 0; i < in.size(); ++i)
      for (int k = (design_.tape.inputs[i].width + 7) / 8 - 1; k >= 0; --k)
        bytes.push_back(static_cast<uint8_t>(static_cast<uint64_t>(in[i]) >> (8 * k)));
    bytes.resize(static_cast<size_t>(frameBytes()), 0xA5); // the rest is ignored
    return bytes;
  }

  std::vector<uint8_t> transfer(const std::vector<uint8_t>& mosi, int clocksPerSclk, int jitter,
                                int abortAfterBits = -1) {
    std::vector<uint8_t> miso(mosi.size());
    EXPECT_EQ(lib_->spi().transfer(model_, mosi.data(), miso.data(), frameBytes(), clocksPerSclk,
                                   jitter, abortAfterBits),
              0)
        << "the peripheral misdrove MISO";
    return miso;
  }
  void idle(uint64_t cycles) { lib_->spi().idle(model_, cycles); }
  bool readyPin() { return lib_->spi().fresh(model_) != 0; }

  /// Checks a full frame's answer for `in`: fresh, sequence `seq`, flags, outputs == tape.
  void expectAnswer(const std::vector<uint8_t>& miso, const std::vector<int64_t>& in, int seq,
                    const std::string& what) {
    const auto& t = design_.tape;
    std::vector<int64_t> expected(t.outputs.size()), scratch(t.numSlots);
    t.run(in.data(), expected.data(), scratch.data());
    for (int k = 0; k < inBytes_ + gap_; ++k)
      EXPECT_EQ(miso[static_cast<size_t>(k)], 0) << what << ": MISO byte " << k;
    uint8_t status = miso[static_cast<size_t>(inBytes_ + gap_)];
    EXPECT_TRUE(status & 0x80) << what << ": the status byte is not fresh";
    EXPECT_EQ((status >> 4) & 7, seq & 7) << what << ": sequence number";
    int flags = 0;
    size_t at = static_cast<size_t>(inBytes_ + gap_ + 1);
    for (size_t k = 0; k < t.outputs.size(); ++k) {
      int bytes = (t.outputs[k].width + 7) / 8;
      uint64_t v = 0;
      for (int j = 0; j < bytes; ++j)
        v = v << 8 | miso[at++];
      int64_t value = static_cast<int64_t>(v << (64 - 8 * bytes)) >> (64 - 8 * bytes);
      EXPECT_EQ(value, expected[k]) << what << ": output " << t.outputs[k].name;
      if (expected[k] == t.outputs[k].qlo || expected[k] == t.outputs[k].qhi)
        flags |= 1 << std::min<size_t>(k, 3);
    }
    EXPECT_EQ(status & 0x0F, flags) << what << ": saturation flags";
  }

private:
  sim::DesignFiles design_;
  std::shared_ptr<sim::RtlLibrary> lib_;
  void* model_ = nullptr;
  int inBytes_ = 0, outBytes_ = 0, gap_ = 0;
};

TEST(Spi, FramesAtThePendulumRateWithASlowJitteredClock) {
  SpiBench bench("pendulum", "pendulum_student.law", "");
  std::mt19937_64 rng(20);
  // 20 Hz: 50 ms of idle bus between frames; sclk about 1 MHz (48 cycles), jittered.
  for (int seq = 1; seq <= 4; ++seq) {
    bench.idle(kClockHz / 20);
    std::vector<int64_t> in = bench.randomInputs(rng);
    bench.expectAnswer(bench.transfer(bench.frame(in), 48, 6), in, seq,
                       "pendulum frame " + std::to_string(seq));
    EXPECT_TRUE(bench.readyPin());
  }
}

TEST(Spi, FramesAtTheDelFlyRateAndRandomGaps) {
  SpiBench bench("delfly", "delfly_pd.law", "");
  std::mt19937_64 rng(200);
  for (int seq = 1; seq <= 12; ++seq) {
    // 200 Hz, the DelFly's control rate, give or take a random gap.
    bench.idle(kClockHz / 200 + rng() % 5000);
    std::vector<int64_t> in = bench.randomInputs(rng);
    int clocksPerSclk = 8 + 2 * static_cast<int>(rng() % 12);
    bench.expectAnswer(bench.transfer(bench.frame(in), clocksPerSclk, 3), in, seq,
                       "delfly frame " + std::to_string(seq));
  }
}

TEST(Spi, AFrameAbortedByCsIsDroppedAndOneNotReadStillCounts) {
  SpiBench bench("abort", "pendulum_student.law", "");
  std::mt19937_64 rng(7);
  std::vector<int64_t> first = bench.randomInputs(rng);
  bench.expectAnswer(bench.transfer(bench.frame(first), 16, 2), first, 1, "first frame");
  // CS rises before the last input bit: nothing is computed, the ready pin stays up.
  for (int bits : {1, 9, bench.inputBits() - 1}) {
    bench.idle(50);
    bench.transfer(bench.frame(bench.randomInputs(rng)), 16, 2, bits);
    bench.idle(200);
    EXPECT_TRUE(bench.readyPin()) << "after a frame aborted at bit " << bits;
  }
  // All the inputs but no read-back: computed (sequence 2), the answer just not collected.
  bench.idle(50);
  bench.transfer(bench.frame(bench.randomInputs(rng)), 16, 2, bench.inputBits());
  bench.idle(200);
  EXPECT_TRUE(bench.readyPin());
  std::vector<int64_t> last = bench.randomInputs(rng);
  bench.idle(50);
  bench.expectAnswer(bench.transfer(bench.frame(last), 16, 2), last, 3, "after the aborts");
}

TEST(Spi, BackToBackFramesAtTheFastestClock) {
  SpiBench bench("fastest", "pendulum_student.law", "");
  std::mt19937_64 rng(8);
  for (int seq = 1; seq <= 100; ++seq) {
    bench.idle(3); // the shortest CS-high time docs/spi.md allows
    std::vector<int64_t> in = bench.randomInputs(rng);
    bench.expectAnswer(bench.transfer(bench.frame(in), sim::kMinClocksPerSclk, 0), in, seq,
                       "frame " + std::to_string(seq));
  }
}

TEST(Spi, ASharedDspCoreBehindThePeripheral) {
  // --dsp 2: the core is busy for its interval and takes a frame only when in_ready is high.
  SpiBench bench("dsp2", "thesis_xyz.law", "--dsp 2 --max-error 0.02");
  std::mt19937_64 rng(9);
  for (int seq = 1; seq <= 30; ++seq) {
    bench.idle(3 + rng() % 40);
    std::vector<int64_t> in = bench.randomInputs(rng);
    bench.expectAnswer(bench.transfer(bench.frame(in), sim::kMinClocksPerSclk, 1), in, seq,
                       "frame " + std::to_string(seq));
  }
}

} // namespace
