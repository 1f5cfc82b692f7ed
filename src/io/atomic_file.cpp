#include "memsnav/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  tmp_ = path_;
  tmp_ += ".tmp." + std::to_string(::getpid());
  out_.open(tmp_, std::ios::out | std::ios::trunc | std::ios::binary);
  // An output that cannot be written is a problem of the user's environment (missing folder, no
  // permission, full disk): InputError naming the path (exit 2), not an internal error.
  if (!out_) throw InputError(path_.string(), 0, "", std::string("cannot create: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::set_permissions(std::filesystem::perms perms) {
  std::filesystem::permissions(tmp_, perms, std::filesystem::perm_options::replace);
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw InputError(path_.string(), 0, "", "write failed (disk full?)");
  out_.close();
  // fsync so that a power loss after rename cannot leave an empty file under the final name.
  try {
    fsync_file(tmp_);
  } catch (const std::system_error&) {
    // As before: a medium that cannot sync still gets the rename (the content is written).
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(path_.string(), 0, "", "cannot rename " + tmp_.string() + " into place: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.commit();
}

namespace {
void fsync_fd_of(const std::filesystem::path& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), std::string("open ") + what + " " + path.string());
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // EINVAL: the file system has no sync for this kind of file (some FUSE and virtual ones); nothing to do.
  if (rc != 0 && err != EINVAL) throw std::system_error(err, std::generic_category(), std::string("fsync ") + what + " " + path.string());
}
}  // namespace

void fsync_file(const std::filesystem::path& path) { fsync_fd_of(path, O_RDONLY, "file"); }

void fsync_parent_directory(const std::filesystem::path& path) {
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  fsync_fd_of(dir, O_RDONLY | O_DIRECTORY, "folder");
}

bool rename_no_replace(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno == EEXIST) return false;
  if (errno != EINVAL && errno != ENOSYS)
    throw std::system_error(errno, std::generic_category(), "rename " + from.string() + " to " + to.string());
  // No RENAME_NOREPLACE here: a hard link is the other atomic "create, never overwrite".
  if (::link(from.c_str(), to.c_str()) == 0) {
    ::unlink(from.c_str());
    return true;
  }
  if (errno == EEXIST) return false;
  if (errno != EPERM && errno != EOPNOTSUPP)
    throw std::system_error(errno, std::generic_category(), "link " + from.string() + " to " + to.string());
  std::error_code ec;
  if (std::filesystem::exists(to, ec)) return false;
  std::filesystem::rename(from, to);
  return true;
}

}  // namespace memsnav::io
