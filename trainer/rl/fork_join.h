// Two pieces of independent work at once, for one training run on two cores: the calling
// thread does the first, a persistent helper thread the second.
//
// Off-policy steps are a chain of products a few hundred microseconds long (the twin critics,
// a layer's weight gradient beside the gradient it passes down), so a hand-off must cost
// microseconds, not a thread start: each side spins briefly before it sleeps. Which thread
// does a piece never changes what it computes, so results are bit-identical for every thread
// count.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

namespace shiftlaw::rl {

/// A counter that one thread advances and another waits past: spin, then sleep.
class Signal {
public:
  uint64_t value() const { return value_.load(); }
  void advance();
  /// Blocks until the value differs from `seen`; returns the new value.
  uint64_t waitPast(uint64_t seen);

private:
  std::atomic<uint64_t> value_{0};
  std::atomic<bool> sleeping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

class ForkJoin {
public:
  /// threads: 1 (everything on the caller) or 2 (a helper thread).
  explicit ForkJoin(int threads = 1);
  ~ForkJoin();
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  int threads() const { return helper_.joinable() ? 2 : 1; }

  /// Runs a() and b(), at once when there is a helper; returns when both are done. An
  /// exception from either is rethrown here, after both have finished. A call from inside a()
  /// or b() runs its two pieces one after the other.
  template <class A, class B> void both(A&& a, B&& b) {
    if (!helper_.joinable() || busy_) {
      a();
      b();
      return;
    }
    using Fn = std::remove_reference_t<B>;
    busy_ = true;
    post([](void* f) { (*static_cast<Fn*>(f))(); }, &b);
    std::exception_ptr mine;
    try {
      a();
    } catch (...) {
      mine = std::current_exception();
    }
    std::exception_ptr theirs = join();
    busy_ = false;
    if (mine) std::rethrow_exception(mine);
    if (theirs) std::rethrow_exception(theirs);
  }

private:
  void post(void (*call)(void*), void* work);
  /// Waits for the helper's piece; returns what it threw, if anything.
  std::exception_ptr join();
  void helperLoop();

  void (*call_)(void*) = nullptr;
  void* work_ = nullptr;
  std::exception_ptr helperError_;
  bool stop_ = false;
  bool busy_ = false; ///< between post and join (read by nested calls on either thread)
  Signal posted_, done_;
  std::thread helper_;
};

} // namespace shiftlaw::rl
