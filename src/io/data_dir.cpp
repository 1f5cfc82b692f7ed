// Data-folder lookup: environment override, else relative to the executable (see data_dir.hpp).
#include "memsnav/io/data_dir.hpp"

#include <cstdlib>
#include <system_error>

#include "memsnav/core/error.hpp"

// Path from the binary folder to the data folder in the install layout; set by CMake from
// GNUInstallDirs. Relative on purpose: the tree can be moved or unpacked anywhere.
#ifndef MEMSNAV_DATA_RELDIR
#define MEMSNAV_DATA_RELDIR "../share/memsnav"
#endif

namespace memsnav::io {
namespace fs = std::filesystem;

namespace {
constexpr const char* kEnv = "MEMSNAV_DATA_DIR";
}  // namespace

fs::path executable_path() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe;
}

fs::path data_dir() {
  std::error_code ec;
  const std::string hint = std::string("set $") + kEnv + " to the folder holding profiles/, scenarios/ and data/ " +
                           "(installed as <prefix>/share/memsnav)";
  if (const char* env = std::getenv(kEnv); env != nullptr && *env != '\0') {
    const fs::path dir(env);
    if (fs::is_directory(dir, ec)) return dir;
    // An explicit override that is wrong is an error, not a reason to look elsewhere.
    throw InputError(dir.string(), 0, "", std::string("$") + kEnv + " names no directory; " + hint);
  }
  const fs::path exe = executable_path();
  if (exe.empty())
    throw InputError("<data folder>", 0, "", "cannot locate the running executable (/proc/self/exe); " + hint);
  const fs::path dir = (exe.parent_path() / MEMSNAV_DATA_RELDIR).lexically_normal();
  if (fs::is_directory(dir, ec)) return dir;
  throw InputError("<data folder>", 0, "",
                   "not found: looked in " + dir.string() + " (" MEMSNAV_DATA_RELDIR " from the executable " +
                       exe.string() + ") and $" + kEnv + " is not set; " + hint);
}

fs::path data_path(const fs::path& relative) { return data_dir() / relative; }

}  // namespace memsnav::io
