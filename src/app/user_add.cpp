// `memsnav user-add` (include/memsnav/app/user_add.hpp).
#include "memsnav/app/user_add.hpp"

#include <stdexcept>

#include "memsnav/app/request.hpp"

namespace memsnav::app {

UserAddResult user_add(const UserAddRequest& q) {
  if (q.password.empty()) throw RequestError("password", "empty password");
  if (q.iterations < io::kMinPasswordIterations || q.iterations > io::kMaxPasswordIterations)
    throw RequestError("iterations", "PBKDF2 iterations outside 1000 .. 10000000");
  std::string line;
  try {
    line = io::password_line(q.name, q.password, q.iterations);
  } catch (const std::invalid_argument& e) {
    throw RequestError("name", e.what());  // password and iterations are checked above
  }
  UserAddResult r;
  try {
    r.replaced = io::store_user_line(q.file, line, q.replace);
  } catch (const io::UserExists& e) {
    // Adding a second line would break the file (serve refuses a name listed twice); changing a
    // password must be asked for.
    throw RequestError("replace", "user '" + q.name + "' already exists in " + q.file.string() +
                                      " (not changed; replace its password on purpose, or choose another name)");
  }
  return r;
}

}  // namespace memsnav::app
