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
  /// Give the file these permissions (applied to the temporary now, so they hold from the rename on;
  /// e.g. those of the file being replaced). Throws std::filesystem::filesystem_error.
  void set_permissions(std::filesystem::perms perms);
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

/// fsync(2) a file's data and metadata to the medium. Throws std::system_error naming the file.
void fsync_file(const std::filesystem::path& path);
/// fsync(2) the folder holding `path` (an empty parent means "."), so that a name created, renamed
/// or removed in it survives a power cut. Throws std::system_error naming the folder.
void fsync_parent_directory(const std::filesystem::path& path);
/// Rename `from` to `to` atomically, never replacing an existing `to`: false when `to` exists
/// (nothing renamed). renameat2(RENAME_NOREPLACE); on a file system without it, link(2) + unlink(2);
/// on one without hard links either (vfat), a check then rename(2), which is not atomic against a
/// second writer of the same name. Throws std::system_error for any other failure.
bool rename_no_replace(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace memsnav::io
