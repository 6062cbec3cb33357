#pragma once
/// Helpers of the DDS tests: per-test domain ids, a child-process guard and bounded waits.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "auv/dds/dds.hpp"

namespace auv::dds::test {

/// Domain of test number index (0..9): distinct per test, and varied by pid so two concurrent ctest runs on
/// one machine rarely share one. Range 1..190: 200 and above belong to the multi-process stack tests.
inline dds_domainid_t domain_for(int index) {
  return static_cast<dds_domainid_t>(1 + (getpid() % 19) * 10 + index);
}

/// Polls pred every 2 ms until it holds or timeout passes (a bounded wait on an event, not a fixed sleep).
template <class Pred>
bool wait_until(Pred pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= until) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

/// A spawned child process (fork + exec) whose stdout is a pipe. The destructor always resumes, kills and
/// reaps it, so no test, passing or failing, leaves a process behind; the child also dies with its parent.
class ChildProcess {
 public:
  /// Starts path with args (argv[0] = path); throws std::runtime_error on failure.
  ChildProcess(const std::string& path, const std::vector<std::string>& args) {
    std::vector<std::string> all{path};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) {
      close(fds[0]);
      close(fds[1]);
      throw std::runtime_error("fork failed");
    }
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    out_fd_ = fds[0];
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { kill_and_reap(); }

  /// The child's pid.
  pid_t pid() const { return pid_; }
  /// Sends sig to the child.
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  /// SIGCONT + SIGKILL + waitpid (idempotent).
  void kill_and_reap() {
    if (pid_ > 0) {
      ::kill(pid_, SIGCONT);
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
    if (out_fd_ >= 0) {
      close(out_fd_);
      out_fd_ = -1;
    }
  }
  /// Reads the child's stdout until a line equal to line arrives (true) or timeout / EOF (false).
  bool wait_for_line(const std::string& line, std::chrono::milliseconds timeout) {
    const std::optional<std::string> got = wait_for_prefix(line, timeout);
    return got && *got == line;
  }
  /// Reads the child's stdout until a line starting with prefix arrives (that line) or timeout / EOF (empty).
  std::optional<std::string> wait_for_prefix(const std::string& prefix, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      for (std::size_t pos; (pos = buffer_.find('\n')) != std::string::npos;) {
        std::string got = buffer_.substr(0, pos);
        buffer_.erase(0, pos + 1);
        if (got.rfind(prefix, 0) == 0) return got;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{out_fd_, POLLIN, 0};
      const int r = poll(&p, 1, static_cast<int>(left.count()));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return std::nullopt;
      char buf[256];
      const ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n <= 0) return std::nullopt;  // the child exited
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
  }

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string buffer_;
};

/// The peer executable (path from CMake).
inline std::string peer_path() { return AUV_DDS_TEST_PEER; }

}  // namespace auv::dds::test
