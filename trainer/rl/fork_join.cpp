#include "trainer/rl/fork_join.h"

#include <chrono>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace shiftlaw::rl {

namespace {

/// How long a waiter spins before it sleeps: longer than a hand-off between the products of
/// one step, shorter than a scheduler quantum.
constexpr auto kSpin = std::chrono::microseconds(50);

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

} // namespace

void Signal::advance() {
  value_.fetch_add(1);
  // Sequentially consistent: either the waiter sees the new value before it sleeps, or this
  // thread sees it sleeping and wakes it.
  if (sleeping_.load()) {
    std::lock_guard lock(mutex_);
    wake_.notify_one();
  }
}

uint64_t Signal::waitPast(uint64_t seen) {
  auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    uint64_t v = value_.load();
    if (v != seen) return v;
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > until) break;
    relax();
  }
  std::unique_lock lock(mutex_);
  sleeping_.store(true);
  wake_.wait(lock, [&] { return value_.load() != seen; });
  sleeping_.store(false);
  return value_.load();
}

ForkJoin::ForkJoin(int threads) {
  if (threads >= 2) helper_ = std::thread([this] { helperLoop(); });
}

ForkJoin::~ForkJoin() {
  if (!helper_.joinable()) return;
  stop_ = true;
  posted_.advance();
  helper_.join();
}

void ForkJoin::post(void (*call)(void*), void* work) {
  call_ = call;
  work_ = work;
  posted_.advance(); // publishes call_ and work_ (sequentially consistent)
}

std::exception_ptr ForkJoin::join() {
  const uint64_t job = posted_.value();
  for (uint64_t d = done_.value(); d != job;)
    d = done_.waitPast(d);
  return std::exchange(helperError_, nullptr);
}

void ForkJoin::helperLoop() {
  uint64_t seen = 0;
  for (;;) {
    seen = posted_.waitPast(seen);
    if (stop_) return;
    try {
      call_(work_);
    } catch (...) {
      helperError_ = std::current_exception();
    }
    done_.advance();
  }
}

} // namespace shiftlaw::rl
