#pragma once
// Runs a check in a forked child as an unprivileged user: root (which the CI containers are) may open
// any file, so a "permission denied" path can only be reached after dropping to nobody. Fork before any
// thread exists in the test process (GoogleTest starts none), and the child only _exits.
#include <grp.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <exception>

namespace memsnav::test {

/// Exit status of check() run as uid/gid 65534 (nobody) when the test runs as root, as the current
/// user otherwise. 125: privileges could not be dropped; 126: check() threw; -1: fork failed or the
/// child did not exit normally.
template <class F>
int run_unprivileged(F&& check) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(125);
    try {
      ::_exit(check());
    } catch (...) {
      ::_exit(126);
    }
  }
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid || !WIFEXITED(st)) return -1;
  return WEXITSTATUS(st);
}

}  // namespace memsnav::test
