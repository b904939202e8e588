#include "pipeline/stage_display.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>

namespace shiftlaw::pipeline {

namespace {

constexpr int kBarWidth = 24;

std::string bar(double fraction) {
  int filled = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * kBarWidth));
  return "[" + std::string(static_cast<size_t>(filled), '#') +
         std::string(static_cast<size_t>(kBarWidth - filled), '.') + "]";
}

std::string count(double done, double total) {
  auto big = [](double v) {
    return v >= 10000 ? fmt::format("{:.0f}k", v / 1000) : fmt::format("{:.0f}", v);
  };
  return big(done) + "/" + big(total);
}

/// A stage's wall time: tenths for seconds, hundredths below one.
std::string stageTime(double seconds) {
  if (seconds < 1) return fmt::format("{:.2f} s", seconds);
  if (seconds < 60) return fmt::format("{:.1f} s", seconds);
  return formatDuration(seconds);
}

} // namespace

StageDisplay::StageDisplay(std::ostream& out, bool terminal, int stageCount)
    : out_(out), terminal_(terminal), count_(stageCount) {}

std::string StageDisplay::prefix() const {
  return fmt::format("[{}/{}] {:<8}", index_, count_, stage_);
}

void StageDisplay::begin(int index, const std::string& stage, const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  index_ = index, stage_ = stage, what_ = what;
  rate_ = RateEstimator(10, 1.0);
  start_ = std::chrono::steady_clock::now();
  lastDraw_ = {};
  lastQuarter_ = 0;
  if (terminal_)
    out_ << prefix() << " " << what_ << "\x1b[K" << std::flush;
  else
    out_ << prefix() << " " << what_ << "\n" << std::flush;
}

void StageDisplay::progress(double done, double total, const std::string& detail) {
  std::lock_guard<std::mutex> lock(mutex_);
  redraw(done, total, detail);
}

void StageDisplay::redraw(double done, double total, const std::string& detail) {
  auto now = std::chrono::steady_clock::now();
  double elapsed = std::chrono::duration<double>(now - start_).count();
  rate_.add(elapsed, done);
  std::optional<double> eta = rate_.eta(total);
  std::string etaText = eta ? "ETA " + formatDuration(*eta) : "ETA -";
  double fraction = total > 0 ? done / total : 0;
  if (terminal_) {
    if (now - lastDraw_ < std::chrono::milliseconds(200) && done < total) return;
    lastDraw_ = now;
    out_ << "\r" << prefix() << " " << bar(fraction) << " " << count(done, total)
         << (detail.empty() ? "" : "  " + detail) << "  " << etaText << "\x1b[K" << std::flush;
    return;
  }
  int quarter = static_cast<int>(4 * fraction);
  if (quarter <= lastQuarter_ || quarter >= 4) return;
  lastQuarter_ = quarter;
  out_ << prefix() << " " << quarter * 25 << " % (" << count(done, total) << ")"
       << (detail.empty() ? "" : ", " + detail) << ", " << etaText << "\n"
       << std::flush;
}

void StageDisplay::done(double seconds, const std::string& facts) {
  std::lock_guard<std::mutex> lock(mutex_);
  out_ << (terminal_ ? "\r" : "") << prefix() << " done in " << stageTime(seconds)
       << (facts.empty() ? "" : ": " + facts) << (terminal_ ? "\x1b[K" : "") << "\n"
       << std::flush;
}

void StageDisplay::cached(int index, const std::string& stage, double seconds,
                          const std::string& facts) {
  std::lock_guard<std::mutex> lock(mutex_);
  index_ = index, stage_ = stage;
  out_ << prefix() << " cached (took " << stageTime(seconds) << ")"
       << (facts.empty() ? "" : ": " + facts) << "\n"
       << std::flush;
}

void StageDisplay::failed() {
  std::lock_guard<std::mutex> lock(mutex_);
  out_ << (terminal_ ? "\r" : "") << prefix() << " FAILED" << (terminal_ ? "\x1b[K" : "") << "\n"
       << std::flush;
}

ProgressCallback StageDisplay::callback() {
  return [this](double done, double total, const std::string& detail) {
    progress(done, total, detail);
  };
}

} // namespace shiftlaw::pipeline
