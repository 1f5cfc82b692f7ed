#pragma once
// The job behind `memsnav user-add`: a login for the `memsnav serve` users file (io/users.hpp).
#include <filesystem>
#include <string>

#include "memsnav/io/users.hpp"

namespace memsnav::app {

struct UserAddRequest {
  std::filesystem::path file;   ///< users file (created when absent)
  std::string name;             ///< user name: 1-64 characters without ':' or whitespace
  std::string password;         ///< not empty; only its PBKDF2 hash is stored
  int iterations = io::kPasswordIterations;  ///< PBKDF2-SHA256 iterations, 1000 .. 10 million
  /// A name already in the file is refused unless this is set; then its line (password) is replaced.
  bool replace = false;
};

struct UserAddResult {
  bool replaced = false;  ///< true: the user existed and got the new password
};

/// Add (or, with replace, re-password) a user. RequestError naming the field: "name" (invalid),
/// "password" (empty), "iterations" (outside 1000 .. 10 million), "replace" (the name exists and replace is false: the
/// file is not touched). InputError for an existing file that is not a users file.
UserAddResult user_add(const UserAddRequest& request);

}  // namespace memsnav::app
