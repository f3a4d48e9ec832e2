#include "svg360/batch/child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace svg360::batch {

namespace {

constexpr size_t kStderrKeep = 64 * 1024;

// Runs in the forked child before exec: only async-signal-safe calls.
[[noreturn]] void ExecChild(const std::vector<char*>& argv, int stderr_write, pid_t parent, const ChildLimits& limits) {
  setpgid(0, 0);                          // its own group: a timeout kills it and nothing else
  prctl(PR_SET_PDEATHSIG, SIGKILL);       // a batch killed with -9 takes its items with it
  if (getppid() != parent) _exit(126);    // the parent died before prctl took effect
  if (limits.memory_bytes > 0) {
    struct rlimit limit = {static_cast<rlim_t>(limits.memory_bytes), static_cast<rlim_t>(limits.memory_bytes)};
    setrlimit(RLIMIT_AS, &limit);
  }
  const int null = open("/dev/null", O_RDWR);
  if (null >= 0) {
    dup2(null, STDIN_FILENO);
    dup2(null, STDOUT_FILENO);
  }
  dup2(stderr_write, STDERR_FILENO);
  // The batch's interrupt handlers are not inherited through exec, but a blocked mask would be.
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const ChildLimits& limits) : limits_(limits) {
  std::vector<char*> raw;
  for (const std::string& a : argv) raw.push_back(const_cast<char*>(a.c_str()));
  raw.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = getpid();
  start_ = std::chrono::steady_clock::now();
  pid_ = fork();
  if (pid_ < 0) {
    close(fds[0]);
    close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid_ == 0) ExecChild(raw, fds[1], parent, limits);
  setpgid(pid_, pid_);  // also from here, so the group exists before we might signal it
  close(fds[1]);
  stderr_fd_ = fds[0];
  fcntl(stderr_fd_, F_SETFL, fcntl(stderr_fd_, F_GETFL) | O_NONBLOCK);
}

ChildProcess::~ChildProcess() {
  if (!done_ && pid_ > 0) Stop(0);
  if (stderr_fd_ >= 0) close(stderr_fd_);
}

void ChildProcess::DrainStderr() {
  if (stderr_fd_ < 0) return;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(stderr_fd_, buffer, sizeof buffer);
    if (n > 0) {
      outcome_.stderr_tail.append(buffer, static_cast<size_t>(n));
      if (outcome_.stderr_tail.size() > 2 * kStderrKeep) {
        outcome_.stderr_tail.erase(0, outcome_.stderr_tail.size() - kStderrKeep);
      }
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) {  // end of file: the child (and anything it started) closed stderr
      close(stderr_fd_);
      stderr_fd_ = -1;
    }
    return;
  }
}

bool ChildProcess::Reap(int options) {
  int status = 0;
  struct rusage usage {};
  pid_t r;
  do {
    r = wait4(pid_, &status, options, &usage);
  } while (r < 0 && errno == EINTR);
  if (r != pid_) return false;
  done_ = true;
  outcome_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  outcome_.peak_memory_bytes = static_cast<int64_t>(usage.ru_maxrss) * 1024;
  if (WIFEXITED(status)) outcome_.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) outcome_.signal = WTERMSIG(status);
  kill(-pid_, SIGKILL);  // anything left in its group
  DrainStderr();
  if (outcome_.stderr_tail.size() > kStderrKeep) {
    outcome_.stderr_tail.erase(0, outcome_.stderr_tail.size() - kStderrKeep);
  }
  return true;
}

bool ChildProcess::Poll() {
  if (done_) return true;
  DrainStderr();
  if (Reap(WNOHANG)) return true;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (limits_.timeout_seconds > 0 && elapsed > limits_.timeout_seconds) {
    outcome_.timed_out = true;
    kill(-pid_, SIGKILL);
    Reap(0);
    return true;
  }
  return false;
}

void ChildProcess::Stop(double grace_seconds) {
  if (done_) return;
  kill(-pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    DrainStderr();
    if (Reap(WNOHANG)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(-pid_, SIGKILL);
  Reap(0);
}

std::string SelfExecutable() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's path (/proc/self/exe): " + ec.message());
  return self.string();
}

}  // namespace svg360::batch
