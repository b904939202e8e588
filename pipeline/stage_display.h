// What `shiftlaw run` prints while it works: one line per stage. On a terminal the line is
// redrawn in place (a bar, the count, a detail such as the best return, the ETA) and ends as
// "done in T: <facts>"; otherwise plain lines, at the start, every quarter and the end, so a
// log file stays short and readable.
#pragma once

#include "support/progress.h"

#include <chrono>
#include <iosfwd>
#include <mutex>
#include <string>

namespace shiftlaw::pipeline {

class StageDisplay {
public:
  StageDisplay(std::ostream& out, bool terminal, int stageCount);

  void begin(int index, const std::string& stage, const std::string& what);
  /// Thread-safe; throttled to a few redraws a second.
  void progress(double done, double total, const std::string& detail);
  void done(double seconds, const std::string& facts);
  void cached(int index, const std::string& stage, double seconds, const std::string& facts);
  /// The stage stopped (an error follows on stderr).
  void failed();

  /// The callback libraries take, bound to this display.
  ProgressCallback callback();

private:
  std::string prefix() const;
  void redraw(double done, double total, const std::string& detail);

  std::ostream& out_;
  bool terminal_;
  int count_, index_ = 0;
  std::string stage_, what_;
  std::mutex mutex_;
  RateEstimator rate_;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  int lastQuarter_ = 0;
};

} // namespace shiftlaw::pipeline
