#pragma once
// Scratch files for the io tests: one folder per process, removed at exit.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace memsnav::test {

inline const std::filesystem::path& io_tmp_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("memsnav_io_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path write_file(const std::string& name, const std::string& content) {
  const auto p = io_tmp_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

inline const std::filesystem::path kShared{MEMSNAV_SHARED_DATA_DIR};
inline const std::filesystem::path kSourceDir{MEMSNAV_SOURCE_DIR};

}  // namespace memsnav::test
