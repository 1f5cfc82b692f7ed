#pragma once
// A child process running a piece of the test in-process (a unit that dies without disconnecting, a
// writer killed mid-transaction). Fork it before the test starts any thread: a child forked from a
// threaded process inherits whatever lock another thread held at that instant (the allocator's, ASan's,
// a mosquitto client's) and can hang forever. The child waits until go(), so it may be created first
// and released once the rest of the test is listening. The destructor kills it, so a failed assertion
// that leaves the test early never leaves a process behind holding CTest's output pipe.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <stdexcept>

namespace memsnav::test {

class ForkedChild {
 public:
  /// Forks now; the child runs `body` after go(), then exits with status 0 (1 when `body` throws).
  explicit ForkedChild(const std::function<void()>& body) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::close(fds[1]);
      char c = 0;
      const bool released = ::read(fds[0], &c, 1) == 1;
      int rc = 0;
      if (released) {
        try {
          body();
        } catch (...) {
          rc = 1;
        }
      }
      ::_exit(rc);  // never return into the test framework in the child
    }
    ::close(fds[0]);
    go_fd_ = fds[1];
  }
  ~ForkedChild() { kill(); }
  ForkedChild(const ForkedChild&) = delete;
  ForkedChild& operator=(const ForkedChild&) = delete;

  /// Lets the child start running its body.
  void go() {
    if (go_fd_ < 0) return;
    const char c = 1;
    (void)!::write(go_fd_, &c, 1);
    ::close(go_fd_);
    go_fd_ = -1;
  }
  /// SIGKILL and reap (idempotent). A child never released exits on its own when the pipe closes.
  void kill() {
    if (go_fd_ >= 0) {
      ::close(go_fd_);
      go_fd_ = -1;
    }
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  pid_t pid_ = -1;
  int go_fd_ = -1;
};

}  // namespace memsnav::test
