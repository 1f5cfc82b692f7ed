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
  if (const char* env = std::getenv(kEnv); env != nullptr && *env != '\0') {
    const fs::path dir(env);
    if (fs::is_directory(dir, ec)) return dir;
    // An explicit override that is wrong is an error, not a reason to look elsewhere.
    throw InputError("<data dir>", 0, kEnv,
                     "memsnav data folder '" + dir.string() + "' (from $" + kEnv + ") is not a directory");
  }
  const fs::path exe = executable_path();
  if (exe.empty())
    throw InputError("<data dir>", 0, kEnv,
                     std::string("cannot locate the running executable (/proc/self/exe) to find the data folder; set $") +
                         kEnv + " to the folder holding profiles/, scenarios/ and data/");
  const fs::path dir = (exe.parent_path() / MEMSNAV_DATA_RELDIR).lexically_normal();
  if (fs::is_directory(dir, ec)) return dir;
  throw InputError("<data dir>", 0, kEnv,
                   "memsnav data folder not found: looked in '" + dir.string() + "' (" MEMSNAV_DATA_RELDIR
                   " from the executable " + exe.string() + ") and $" + kEnv +
                   " is not set; set it to the folder holding profiles/, scenarios/ and data/ "
                   "(installed as <prefix>/share/memsnav)");
}

fs::path data_path(const fs::path& relative) { return data_dir() / relative; }

}  // namespace memsnav::io
