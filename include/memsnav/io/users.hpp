#pragma once
// The command post's users file (`memsnav serve --users FILE`): one line per user,
//   name:pbkdf2-sha256:ITERATIONS:SALT_HEX:HASH_HEX
// (PBKDF2-HMAC-SHA256 through OpenSSL, 32-byte hash, 16-byte random salt); '#' starts a comment line.
// Passwords are never stored; `memsnav user-add` writes a line. Also: random session tokens.
#include <filesystem>
#include <string>
#include <vector>

namespace memsnav::io {

/// Default work factor of new hashes (about 0.1 s on a laptop core; a login is rare, a guess is costly).
inline constexpr int kPasswordIterations = 200'000;

/// One users-file line for name/password with a fresh random salt. std::invalid_argument for a name
/// with ':' or whitespace, an empty password, or iterations < 1000.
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

/// `bytes` random bytes from the OS (OpenSSL RAND_bytes) as lower-case hex.
std::string random_hex(std::size_t bytes);

}  // namespace memsnav::io
