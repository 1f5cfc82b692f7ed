#pragma once
// Scratch files for the io tests: one folder per process, removed at exit.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "memsnav/core/sample.hpp"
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

/// A run-store path under io_tmp_dir()/FOLDER with no database, journal or WAL left from an earlier test.
inline std::filesystem::path fresh_run_path(const std::string& folder, const std::string& name) {
  const auto p = io_tmp_dir() / folder / name;
  std::filesystem::create_directories(p.parent_path());
  for (const char* s : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(p.string() + s);
  return p;
}

/// Six counts channels (a 3-axis accelerometer and gyro through an ADC).
inline Layout six_counts() {
  Layout l;
  for (const char* n : {"acc_x_counts", "acc_y_counts", "acc_z_counts", "gyro_x_counts", "gyro_y_counts", "gyro_z_counts"})
    l.channels.push_back({n, Unit::counts});
  return l;
}

inline const std::filesystem::path kShared{MEMSNAV_SHARED_DATA_DIR};
inline const std::filesystem::path kSourceDir{MEMSNAV_SOURCE_DIR};

}  // namespace memsnav::test
