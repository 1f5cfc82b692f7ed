// Users file with PBKDF2 password hashes (include/memsnav/io/users.hpp).
#include "memsnav/io/users.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <fstream>
#include <system_error>
#include <sstream>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"

namespace memsnav::io {
namespace {

std::string to_hex(const std::vector<unsigned char>& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (const unsigned char c : b) {
    s += digits[c >> 4];
    s += digits[c & 15];
  }
  return s;
}

bool from_hex(const std::string& s, std::vector<unsigned char>& out) {
  if (s.size() % 2 != 0 || s.empty()) return false;
  out.clear();
  auto nib = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < s.size(); i += 2) {
    const int hi = nib(s[i]), lo = nib(s[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out.push_back(static_cast<unsigned char>(hi * 16 + lo));
  }
  return true;
}

std::vector<unsigned char> random_bytes(std::size_t n) {
  std::vector<unsigned char> b(n);
  if (RAND_bytes(b.data(), static_cast<int>(n)) != 1) throw std::runtime_error("no random bytes from OpenSSL");
  return b;
}

std::vector<unsigned char> pbkdf2(const std::string& password, const std::vector<unsigned char>& salt, int iterations,
                                  std::size_t len) {
  std::vector<unsigned char> out(len);
  if (PKCS5_PBKDF2_HMAC(password.data(), static_cast<int>(password.size()), salt.data(), static_cast<int>(salt.size()),
                        iterations, EVP_sha256(), static_cast<int>(len), out.data()) != 1)
    throw std::runtime_error("PBKDF2 failed");
  return out;
}

bool valid_user_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  for (const char c : n)
    if (c == ':' || c == ' ' || c == '\t' || c == '\n' || c == '\r') return false;
  return true;
}

}  // namespace

std::string random_hex(std::size_t bytes) { return to_hex(random_bytes(bytes)); }

std::string password_line(const std::string& name, const std::string& password, int iterations) {
  if (!valid_user_name(name)) throw std::invalid_argument("user name must be 1-64 characters without ':' or spaces");
  if (password.empty()) throw std::invalid_argument("empty password");
  if (iterations < kMinPasswordIterations || iterations > kMaxPasswordIterations)
    throw std::invalid_argument("PBKDF2 iterations outside 1000 .. 10000000");
  const auto salt = random_bytes(16);
  return name + ":pbkdf2-sha256:" + std::to_string(iterations) + ":" + to_hex(salt) + ":" +
         to_hex(pbkdf2(password, salt, iterations, 32));
}

UsersFile UsersFile::parse(const std::string& text, const std::string& file) {
  UsersFile f;
  std::istringstream in(text);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i == line.size() || line[i] == ':') {
        parts.push_back(line.substr(start, i - start));
        start = i + 1;
      }
    }
    if (parts.size() != 5) throw InputError(file, n, "", "expected name:pbkdf2-sha256:ITERATIONS:SALT:HASH");
    User u;
    u.name = parts[0];
    if (!valid_user_name(u.name)) throw InputError(file, n, "name", "invalid user name");
    if (parts[1] != "pbkdf2-sha256") throw InputError(file, n, "scheme", "unknown hash scheme '" + parts[1] + "'");
    try {
      std::size_t used = 0;
      u.iterations = std::stoi(parts[2], &used);
      if (used != parts[2].size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(file, n, "iterations", "not an integer");
    }
    if (u.iterations < kMinPasswordIterations) throw InputError(file, n, "iterations", "below 1000");
    if (u.iterations > kMaxPasswordIterations)
      throw InputError(file, n, "iterations", "above 10000000 (a login would take minutes)");
    if (!from_hex(parts[3], u.salt) || u.salt.size() < 8 || u.salt.size() > 64)
      throw InputError(file, n, "salt", "not 8 .. 64 bytes of hex");
    if (!from_hex(parts[4], u.hash) || u.hash.size() < 16 || u.hash.size() > 64)
      throw InputError(file, n, "hash", "not a hex hash of 16 .. 64 bytes");
    for (const auto& other : f.users_)
      if (other.name == u.name) throw InputError(file, n, "name", "user '" + u.name + "' listed twice");
    f.users_.push_back(std::move(u));
  }
  return f;
}

UsersFile UsersFile::load(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "", "cannot read the users file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse(s.str(), path.string());
}

bool store_user_line(const std::filesystem::path& path, const std::string& line, bool replace) {
  const auto colon = line.find(':');
  if (colon == std::string::npos || line.find('\n') != std::string::npos)
    throw std::invalid_argument("store_user_line: not a users-file line");
  const std::string name = line.substr(0, colon);
  (void)UsersFile::parse(line, "<new line>");  // the line itself must parse (name, scheme, hex)
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  std::string text;
  if (exists) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string(), 0, "", "cannot read the users file");
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
    (void)UsersFile::parse(text, path.string());  // never add to a broken file
  }
  // Where the user's line is (parse() has refused a name listed twice, so there is at most one).
  std::size_t at = std::string::npos, end = 0;
  for (std::size_t start = 0; start < text.size(); start = end + 1) {
    end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (text[start] != '#' && text.compare(start, colon + 1, line, 0, colon + 1) == 0) {
      at = start;
      break;
    }
  }
  if (at == std::string::npos) {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    if (!text.empty() && text.back() != '\n') out << '\n';  // a last line without its newline
    out << line << '\n';
    out.flush();
    if (!out) throw InputError(path.string(), 0, "", "cannot write the users file");
    return false;
  }
  if (!replace) throw UserExists(path.string(), name);
  // The old line up to its newline (a trailing '\r' of a CRLF file goes with it).
  std::size_t old_end = end;
  if (old_end > at && text[old_end - 1] == '\r') --old_end;
  text.replace(at, old_end - at, line);
  AtomicFile f(path);
  f.set_permissions(std::filesystem::status(path).permissions());
  f.stream() << text;
  f.commit();
  return true;
}

bool UsersFile::check(const std::string& name, const std::string& password) const {
  for (const auto& u : users_) {
    if (u.name != name) continue;
    const auto h = pbkdf2(password, u.salt, u.iterations, u.hash.size());
    return CRYPTO_memcmp(h.data(), u.hash.data(), h.size()) == 0;
  }
  return false;
}

}  // namespace memsnav::io
