#pragma once
// Helpers for the legacy-pipeline tests: hand-built count files, running the CLI (through cli_run.hpp).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace memsnav::test {

namespace fs = std::filesystem;

inline void write_text(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// One value per line, as the report's files.
template <class T>
std::string lines(std::initializer_list<T> v) {
  std::ostringstream s;
  s.precision(17);
  for (const T& x : v) s << x << "\n";
  return s.str();
}

/// Reads one number per line.
inline std::vector<double> read_numbers(const fs::path& p) {
  std::ifstream f(p);
  std::vector<double> v;
  double x;
  while (f >> x) v.push_back(x);
  return v;
}

struct CliResult {
  int status = -1;
  std::string out;
  std::string err;
};

/// `memsnav <args>` with stdout and stderr apart (the shared runner, cli_run.hpp); scratch is unused
/// now that the runner keeps its own stderr file.
inline CliResult run_cli(const std::string& args, const fs::path& /*scratch*/) {
  RunOptions o;
  o.streams = Streams::separate;
  const CmdResult c = run_memsnav(args, o);
  return CliResult{c.rc, c.out, c.err};
}

}  // namespace memsnav::test
