// One item's isolation: a child process of its own (the same svg360 binary), in its own process
// group, with a wall-clock limit, an address-space limit, and death when the batch dies.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace svg360::batch {

struct ChildLimits {
  double timeout_seconds = 300;  // wall clock; 0 = none
  int64_t memory_bytes = 0;      // RLIMIT_AS of the child; 0 = none
};

// How a child ended.
struct ChildOutcome {
  int exit_code = -1;      // when it exited, else -1
  int signal = 0;          // the signal that killed it, else 0
  bool timed_out = false;  // we killed it at the time limit
  double seconds = 0;
  int64_t peak_memory_bytes = 0;  // ru_maxrss
  std::string stderr_tail;        // the last 64 KiB it wrote on stderr
};

class ChildProcess {
 public:
  // Starts argv[0] with argv (stdout to /dev/null, stderr captured). Throws std::runtime_error
  // when fork or the pipe fails; a failed exec shows as exit code 127.
  ChildProcess(const std::vector<std::string>& argv, const ChildLimits& limits);
  ~ChildProcess();  // kills the child's group and reaps it if it still runs
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  int stderr_fd() const { return stderr_fd_; }
  // Reads what is there on stderr without blocking.
  void DrainStderr();
  // Reaps the child if it has ended, or kills it (SIGKILL to its group) past the time limit.
  // Returns true once it has ended; outcome() is then final.
  bool Poll();
  // Asks the child to stop (SIGTERM to its group: it removes its temporary folder), then
  // SIGKILL after `grace_seconds`; returns when it has been reaped.
  void Stop(double grace_seconds);
  const ChildOutcome& outcome() const { return outcome_; }

 private:
  bool Reap(int options);
  pid_t pid_ = -1;
  int stderr_fd_ = -1;
  bool done_ = false;
  ChildLimits limits_;
  std::chrono::steady_clock::time_point start_;
  ChildOutcome outcome_;
};

// This process's executable (/proc/self/exe).
std::string SelfExecutable();

}  // namespace svg360::batch
