#pragma once
// Scratch files for the io tests: one folder per process, removed at exit.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include "scratch.hpp"

namespace memsnav::test {

inline const std::filesystem::path& io_tmp_dir() {
  static const ScratchDir dir("io");
  return dir.path();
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
