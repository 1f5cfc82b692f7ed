#pragma once
// Helpers for the legacy-pipeline tests: scratch folders, hand-built count files, running the CLI.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace memsnav::test {

namespace fs = std::filesystem;

/// A fresh empty folder under the temp dir, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    path_ = fs::temp_directory_path() / ("memsnav_legacy_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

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

/// Runs `memsnav <args>` through the shell, capturing stdout and stderr.
inline CliResult run_cli(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "cli_stdout.txt";
  const fs::path err = scratch / "cli_stderr.txt";
  const std::string cmd = std::string("'") + MEMSNAV_EXE + "' " + args + " >'" + out.string() + "' 2>'" +
                          err.string() + "'";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

}  // namespace memsnav::test
