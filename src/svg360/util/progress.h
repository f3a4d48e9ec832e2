// Progress reporting on stderr and cooperative interruption (SIGINT/SIGTERM).
//
// Long loops call Progress::Tick(); it logs at most every ~0.5 s and throws Interrupted when a
// signal arrived, so the stack unwinds and AtomicOutputDir removes the half-written output.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>

namespace svg360 {

class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted by signal") {}
};

// Installs SIGINT/SIGTERM handlers that set a flag (async-signal-safe).
void InstallInterruptHandlers();
// Throws Interrupted when a signal has arrived.
void ThrowIfInterrupted();
// The signal number received, 0 if none.
int ReceivedSignal();

class Progress {
 public:
  Progress(std::string stage, int total);
  ~Progress();
  void Tick();  // thread-safe

 private:
  std::string stage_;
  int total_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace svg360
