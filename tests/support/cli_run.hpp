#pragma once
// Runs the built memsnav executable (MEMSNAV_EXE) for CLI tests: the one runner every CLI test uses.
#include <sys/wait.h>

#include <array>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.hpp"

namespace memsnav::test {

struct CmdResult {
  int rc = -1;        ///< exit status, -1 when the process did not exit normally
  std::string out;    ///< stdout (and stderr, interleaved, with Streams::merged)
  std::string err;    ///< stderr with Streams::separate, empty otherwise
};

/// Which output streams end up where in CmdResult.
enum class Streams { merged, stdout_only, separate };

struct RunOptions {
  Streams streams = Streams::merged;
  std::string env;    ///< "NAME=value ..." set for this run only ("NAME=" clears one)
  std::string stdin_file;  ///< file given to stdin; empty = stdin of the test
};

/// `[ENV] memsnav ARGS` with its output captured as opt.streams says; args are passed to the shell as
/// written (quote paths with spaces).
inline CmdResult run_memsnav(const std::string& args, const RunOptions& opt) {
  std::string cmd = opt.env.empty() ? "" : opt.env + " ";
  cmd += std::string("'") + MEMSNAV_EXE + "' " + args;
  if (!opt.stdin_file.empty()) cmd += " <'" + opt.stdin_file + "'";
  // The stderr file lives in a directory unique to this call, removed on return.
  ScratchDir tmp("stderr");
  const std::string err_file = (tmp / "stderr.txt").string();
  switch (opt.streams) {
    case Streams::merged: cmd += " 2>&1"; break;
    case Streams::stdout_only: cmd += " 2>/dev/null"; break;
    case Streams::separate: cmd += " 2>'" + err_file + "'"; break;
  }
  CmdResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (opt.streams == Streams::separate) {
    std::ifstream f(err_file, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    r.err = ss.str();
  }
  return r;
}

/// run_memsnav with only the stream choice.
inline CmdResult run_memsnav(const std::string& args, Streams streams = Streams::merged) {
  RunOptions o;
  o.streams = streams;
  return run_memsnav(args, o);
}

/// stdout of `memsnav ARGS` (stderr dropped); rc gets the exit status.
inline std::string stdout_of(const std::string& args, int& rc) {
  const auto r = run_memsnav(args, Streams::stdout_only);
  rc = r.rc;
  return r.out;
}

/// The bundled recording of the report's test bed (data/sample-run.csv in the source tree).
inline std::filesystem::path sample_run_csv() { return std::filesystem::path(MEMSNAV_SOURCE_DIR) / "data" / "sample-run.csv"; }

/// The shared real IMU data (../shared/data), as a string for building command lines.
inline const std::string kSharedDataDir = MEMSNAV_SHARED_DATA_DIR;

}  // namespace memsnav::test
