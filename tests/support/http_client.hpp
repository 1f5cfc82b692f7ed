#pragma once
// A minimal HTTP/1.1 client for tests against `memsnav serve` on loopback: one request per connection
// (Connection: close), Content-Length or read-to-close bodies. Not for chunked streams (use max_bytes
// with a timeout to peek at one).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cctype>
#include <string>

#include <nlohmann/json.hpp>

namespace memsnav::test {

struct HttpReply {
  int status = 0;
  std::string headers, body;
  /// Value of a response header (first match, case-sensitive name as httplib writes it), "" when absent.
  std::string header(const std::string& name) const {
    const auto p = headers.find(name + ": ");
    if (p == std::string::npos) return "";
    const auto e = headers.find("\r\n", p);
    return headers.substr(p + name.size() + 2, e - p - name.size() - 2);
  }
};

inline HttpReply http_request(int port, const std::string& method, const std::string& path,
                              const std::string& cookie = "", const std::string& body = "",
                              std::size_t max_bytes = 64 << 20, int timeout_ms = 5000) {
  HttpReply r;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return r;
  }
  std::string req = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!cookie.empty()) req += "Cookie: " + cookie + "\r\n";
  if (!body.empty() || method == "POST")
    req += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  (void)!::write(fd, req.data(), req.size());
  std::string all;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    all.append(buf, static_cast<std::size_t>(n));
    if (all.size() >= max_bytes) break;
    // A server that keeps the connection open despite "Connection: close" (chromedriver): stop at the
    // end of a Content-Length body.
    const auto he = all.find("\r\n\r\n");
    if (he != std::string::npos) {
      std::string head = all.substr(0, he);
      for (auto& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const auto cl = head.find("content-length:");
      if (cl != std::string::npos) {
        const std::size_t len = std::stoul(head.substr(head.find_first_not_of(' ', cl + 15)));
        if (all.size() >= he + 4 + len) break;
      }
    }
  }
  ::close(fd);
  const auto head_end = all.find("\r\n\r\n");
  if (all.size() < 12 || head_end == std::string::npos) return r;
  r.status = std::stoi(all.substr(9, 3));
  r.headers = all.substr(0, head_end + 2);
  r.body = all.substr(head_end + 4);
  return r;
}

/// The page login of the incident tests (the users file that local_serve_request writes).
inline constexpr const char* kChiefUser = "chief";
inline constexpr const char* kChiefPassword = "hose-42";

/// POST /login; the session cookie as a Cookie header value ("name=value"), empty when refused.
inline std::string login_cookie(int port, const std::string& user = kChiefUser,
                                const std::string& password = kChiefPassword) {
  const auto r = http_request(port, "POST", "/login", "",
                              nlohmann::json({{"user", user}, {"password", password}}).dump());
  const std::string c = r.header("Set-Cookie");
  return c.substr(0, c.find(';'));
}

/// GET `path` with the session cookie; the parsed JSON body, or a null json when the status is not 200
/// or the body is not JSON.
inline nlohmann::json get_json(int port, const std::string& path, const std::string& cookie) {
  const auto r = http_request(port, "GET", path, cookie);
  return r.status == 200 ? nlohmann::json::parse(r.body, nullptr, false) : nlohmann::json();
}

}  // namespace memsnav::test
