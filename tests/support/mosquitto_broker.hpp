#pragma once
// A real mosquitto broker for tests: a free loopback port, a generated config with a password per user
// (mosquitto_passwd) and the telemetry ACL of docs/telemetry.md (a unit writes only under its own name
// and reads only its own resend requests, "command-post" reads everything and writes resend requests). Started in the constructor, killed in the destructor; kill() and
// start() again simulate a broker outage on the same port.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace memsnav::test {

/// The broker logins of the incident tests: the command post and three units (name -> password).
inline const std::map<std::string, std::string> kIncidentLogins = {
    {"command-post", "cp-secret"}, {"E1", "e1-pw"}, {"E2", "e2-pw"}, {"E3", "e3-pw"}};

/// A TCP port on 127.0.0.1 that was free a moment ago.
inline int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// True when something accepts TCP connections on 127.0.0.1:port.
inline bool port_open(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

/// The login name of this process (mosquitto started as root drops to this user instead of "mosquitto").
inline std::string current_user() {
  const passwd* pw = ::getpwuid(::getuid());
  return pw ? pw->pw_name : "root";
}

class MosquittoBroker {
 public:
  /// users: login -> password. dir: where config, password file, ACL and log go.
  /// tls: also a TLS listener (tls_port()) with a self-signed certificate for 127.0.0.1 (cert_file()).
  MosquittoBroker(std::filesystem::path dir, std::map<std::string, std::string> users, bool tls = false)
      : dir_(std::move(dir)), port_(free_loopback_port()), tls_port_(0) {
    while (tls && (tls_port_ == 0 || tls_port_ == port_)) tls_port_ = free_loopback_port();
    const auto pw = dir_ / "passwd";
    bool first = true;
    for (const auto& [user, pass] : users) {
      const std::string cmd = "mosquitto_passwd -b " + std::string(first ? "-c " : "") + "'" + pw.string() + "' '" +
                              user + "' '" + pass + "' >/dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("mosquitto_passwd failed");
      first = false;
    }
    std::ofstream(dir_ / "acl") << "pattern write memsnav/v1/+/%u/#\n"
                                   "pattern read memsnav/v1/+/%u/resend\n"
                                   "user command-post\ntopic read memsnav/v1/#\n"
                                   "topic write memsnav/v1/+/+/resend\n";
    std::ofstream(dir_ / "mosquitto.conf")
        << "listener " << port_ << " 127.0.0.1\nallow_anonymous false\npassword_file " << pw.string()
        << "\nacl_file " << (dir_ / "acl").string() << "\npersistence true\npersistence_location " << dir_.string()
        << "/\nautosave_interval 1\nmax_packet_size 65536\n"
        << "user " << current_user() << "\n"
        << "log_dest file " << (dir_ / "mosquitto.log").string() << "\nlog_type all\n";
    if (tls) {
      const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=127.0.0.1 "
                              "-addext subjectAltName=IP:127.0.0.1 -keyout '" + key_file().string() +
                              "' -out '" + cert_file().string() + "' >/dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("openssl req failed");
      std::ofstream(dir_ / "mosquitto.conf", std::ios::app)
          << "listener " << tls_port_ << " 127.0.0.1\ncafile " << cert_file().string() << "\ncertfile "
          << cert_file().string() << "\nkeyfile " << key_file().string() << "\n";
    }
    start();
  }
  ~MosquittoBroker() { kill(); }
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  void start() {
    if (pid_ > 0) return;
    const std::string conf = (dir_ / "mosquitto.conf").string();
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execlp("mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!port_open(port_) || (tls_port_ > 0 && !port_open(tls_port_))) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill();  // a throwing constructor runs no destructor: never leave the broker behind
        throw std::runtime_error("mosquitto did not start: " + log());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  /// SIGKILL: no clean disconnects, so the broker's clients see a dead link.
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }
  /// The broker's process id (-1 while killed): for reading its /proc status.
  pid_t pid() const { return pid_; }
  int tls_port() const { return tls_port_; }
  std::filesystem::path cert_file() const { return dir_ / "cert.pem"; }
  std::filesystem::path key_file() const { return dir_ / "key.pem"; }
  std::string url() const { return "mqtt://127.0.0.1:" + std::to_string(port_); }
  std::string log() const {
    std::ifstream f(dir_ / "mosquitto.log");
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }

 private:
  std::filesystem::path dir_;
  int port_;
  int tls_port_;
  pid_t pid_ = -1;
};

}  // namespace memsnav::test
