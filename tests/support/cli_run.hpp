#pragma once
// Runs the built memsnav executable (MEMSNAV_EXE) for CLI tests: exit code and stdout+stderr together.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace memsnav::test {

struct CmdResult {
  int rc = -1;        ///< exit status, -1 when the process did not exit normally
  std::string out;    ///< stdout and stderr, interleaved
};

/// Which output streams end up in CmdResult::out.
enum class Streams { merged, stdout_only };

/// `memsnav ARGS 2>&1` (or with stderr discarded); args are passed to the shell as written.
inline CmdResult run_memsnav(const std::string& args, Streams streams = Streams::merged) {
  const std::string cmd =
      std::string(MEMSNAV_EXE) + " " + args + (streams == Streams::merged ? " 2>&1" : " 2>/dev/null");
  CmdResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) r.out += buf.data();
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace memsnav::test
