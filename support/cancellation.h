// Ctrl-C (SIGINT) and SIGTERM without half-written outputs. The handler removes every
// temporary file still registered (an atomic write in progress), then ends the process by the
// signal, so the shell sees the usual status (130 for SIGINT). A critical section (writing a
// design directory, which must appear whole or not at all) defers the signal to its end.
#pragma once

#include <string>

namespace shiftlaw {

/// Installs the SIGINT and SIGTERM handlers (once; later calls do nothing).
void installCancellationHandlers();

/// A temporary path that the signal handler unlinks if the process is interrupted while it is
/// registered. Paths longer than 4095 bytes, or more than 256 at once, are not tracked (they are
/// then only removed by the ordinary error paths).
class TemporaryPath {
public:
  explicit TemporaryPath(const std::string& path);
  ~TemporaryPath();
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;

private:
  int slot_;
};

/// While one is alive, a signal waits: it takes effect when the last one ends.
class CriticalSection {
public:
  CriticalSection();
  ~CriticalSection();
  CriticalSection(const CriticalSection&) = delete;
  CriticalSection& operator=(const CriticalSection&) = delete;
};

} // namespace shiftlaw
