#include "svg360/util/progress.h"

#include <csignal>

#include <spdlog/spdlog.h>

namespace svg360 {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnSignal(int sig) { g_signal = sig; }
}  // namespace

void InstallInterruptHandlers() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

int ReceivedSignal() { return g_signal; }

void ThrowIfInterrupted() {
  if (g_signal != 0) throw Interrupted();
}

Progress::Progress(std::string stage, int total)
    : stage_(std::move(stage)), total_(total), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  spdlog::info("{}: {}/{} done in {:.2f} s", stage_, done_.load(), total_, seconds);
}

void Progress::Tick() {
  ThrowIfInterrupted();
  const int done = ++done_;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (now - last_ > std::chrono::milliseconds(500)) {
    last_ = now;
    spdlog::info("{}: {}/{}", stage_, done, total_);
  }
}

}  // namespace svg360
