#pragma once
// `memsnav ARGS` as a child process (fork + exec of MEMSNAV_EXE), output appended to a log file: for
// tests that kill, stop or restart a whole `memsnav serve`. Between fork and exec the child only calls
// async-signal-safe functions on memory prepared before the fork, so it may be started after the test
// has threads (contrast forked_child.hpp). The destructor kills it.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace memsnav::test {

class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> args, const std::filesystem::path& log) : args_(std::move(args)) {
    exe_ = MEMSNAV_EXE;
    argv_.push_back(exe_.data());
    for (auto& a : args_) argv_.push_back(a.data());
    argv_.push_back(nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) throw std::runtime_error("cannot open " + log.string());
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(argv_[0], argv_.data());
      ::_exit(127);
    }
    ::close(fd);
    if (pid_ < 0) throw std::runtime_error("fork failed");
  }
  ~ChildProcess() { kill(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// SIGKILL and reap (idempotent).
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGCONT);  // a stopped child is reaped as well
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  /// Sends a signal (SIGSTOP / SIGCONT to freeze and thaw it).
  void signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  /// SIGTERM (a clean stop) and waits up to `timeout` for the exit, then SIGKILL. Returns the exit
  /// status (waitpid's), or -1 when it had to be killed.
  int terminate(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGCONT);
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill();
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid_ = -1;
    return status;
  }

 private:
  std::string exe_;
  std::vector<std::string> args_;
  std::vector<char*> argv_;
  pid_t pid_ = -1;
};

}  // namespace memsnav::test
