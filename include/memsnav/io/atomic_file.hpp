#pragma once
// Crash-safe output: write to "<path>.tmp.<pid>", flush, fsync, rename over <path>. A reader never sees
// a half-written file under its final name; on error or destruction without commit() the temporary is
// removed.
#include <filesystem>
#include <fstream>
#include <string>

namespace memsnav::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  /// Flush, fsync and rename into place. Throws InputError naming the file on failure (exit 2: an environment problem).
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Write a whole string to `path` atomically.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

}  // namespace memsnav::io
