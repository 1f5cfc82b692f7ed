#pragma once
// The command post's users file (`memsnav serve --users FILE`): one line per user,
//   name:pbkdf2-sha256:ITERATIONS:SALT_HEX:HASH_HEX
// (PBKDF2-HMAC-SHA256 through OpenSSL, 32-byte hash, 16-byte random salt); '#' starts a comment line.
// Passwords are never stored; `memsnav user-add` writes a line. Also: random session tokens.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace memsnav::io {

/// Default work factor of new hashes (about 0.1 s on a laptop core; a login is rare, a guess is costly).
inline constexpr int kPasswordIterations = 200'000;
/// Bounds on a users-file line: iterations 1000 .. 10 million (one login check at the upper bound takes
/// seconds; above it a mistyped file would block the server's login for minutes), salt 8 .. 64 bytes,
/// hash 16 .. 64 bytes.
inline constexpr int kMinPasswordIterations = 1'000;
inline constexpr int kMaxPasswordIterations = 10'000'000;

/// One users-file line for name/password with a fresh random salt. std::invalid_argument for a name
/// with ':' or whitespace, an empty password, or iterations outside kMin/kMaxPasswordIterations.
std::string password_line(const std::string& name, const std::string& password,
                          int iterations = kPasswordIterations);

class UsersFile {
 public:
  /// Reads the file. InputError(file, line, field, ...) for a malformed line or a missing file.
  static UsersFile load(const std::filesystem::path& path);
  /// Parses lines (file is the name used in errors).
  static UsersFile parse(const std::string& text, const std::string& file);
  /// True when the user exists and the password matches (constant-time comparison).
  bool check(const std::string& name, const std::string& password) const;
  std::size_t size() const { return users_.size(); }

 private:
  struct User {
    std::string name;
    int iterations = 0;
    std::vector<unsigned char> salt, hash;
  };
  std::vector<User> users_;
};

/// Thrown by store_user_line when the user is in the file already and replacing was not asked for.
class UserExists : public std::runtime_error {
 public:
  UserExists(const std::string& file, const std::string& name)
      : std::runtime_error(file + ": user '" + name + "' already exists"), file_(file), name_(name) {}
  const std::string& file() const noexcept { return file_; }
  const std::string& name() const noexcept { return name_; }

 private:
  std::string file_, name_;
};

/// Store `line` (a password_line) for its user in the users file at `path`, created when absent. A
/// user not in the file is appended (the file's own bytes and permissions untouched, as `>>` would).
/// A user already in it: UserExists when `replace` is false (the file is not touched); else its line
/// is replaced in place and the file rewritten atomically (write to a temporary, fsync, rename; the
/// old file's permissions kept; comments and the other users stay as they were, in order). Returns true
/// when a line was replaced. InputError (file, line, field) for an existing file that does not parse
/// (nothing is written to a broken file); std::invalid_argument for a `line` that is not a user line.
bool store_user_line(const std::filesystem::path& path, const std::string& line, bool replace);

/// `bytes` random bytes from the OS (OpenSSL RAND_bytes) as lower-case hex.
std::string random_hex(std::size_t bytes);

}  // namespace memsnav::io
