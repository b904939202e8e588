#include "support/cancellation.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <unistd.h>

namespace shiftlaw {

namespace {

constexpr int kSlots = 256;
constexpr size_t kPathMax = 4096;

// Fixed storage: the handler may only read memory that no allocation moves.
std::atomic<int> slotState[kSlots]; // 0 free, 1 being written, 2 registered
char slotPath[kSlots][kPathMax];
std::atomic<int> criticalDepth{0};
std::atomic<int> pendingSignal{0};

void removeRegistered() {
  for (int i = 0; i < kSlots; ++i)
    if (slotState[i].load() == 2) ::unlink(slotPath[i]);
}

[[noreturn]] void terminateBy(int sig) {
  removeRegistered();
  static const char msg[] = "\nshiftlaw: interrupted; no partial output left\n";
  ssize_t ignored = ::write(2, msg, sizeof msg - 1);
  (void)ignored;
  // End by the signal itself (the shell then reports 130 for SIGINT): default action, and
  // unblocked, since a handler runs with its own signal blocked.
  std::signal(sig, SIG_DFL);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  sigprocmask(SIG_UNBLOCK, &set, nullptr);
  std::raise(sig);
  ::_exit(128 + sig);
}

extern "C" void onSignal(int sig) {
  if (criticalDepth.load() > 0) {
    pendingSignal.store(sig);
    return;
  }
  terminateBy(sig);
}

} // namespace

void installCancellationHandlers() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

TemporaryPath::TemporaryPath(const std::string& path) : slot_(-1) {
  if (path.size() >= kPathMax) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (slotState[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(slotPath[i], path.c_str(), path.size() + 1);
      slotState[i].store(2);
      slot_ = i;
      return;
    }
  }
}

TemporaryPath::~TemporaryPath() {
  if (slot_ >= 0) slotState[slot_].store(0);
}

CriticalSection::CriticalSection() {
  criticalDepth.fetch_add(1);
}

CriticalSection::~CriticalSection() {
  if (criticalDepth.fetch_sub(1) == 1) {
    int sig = pendingSignal.exchange(0);
    if (sig != 0) terminateBy(sig);
  }
}

} // namespace shiftlaw
