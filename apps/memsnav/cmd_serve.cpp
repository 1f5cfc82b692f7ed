// `memsnav serve`: the incident-command server (include/memsnav/app/serve.hpp, docs/telemetry.md), and
// `memsnav user-add`: a login for its users file (password read from standard input; app/user_add.hpp).
#include <atomic>
#include <csignal>
#include <filesystem>
#include <memory>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "command.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/app/user_add.hpp"
#include "memsnav/core/error.hpp"
#include "request_errors.hpp"

namespace serve_command {
namespace {
using namespace memsnav;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

// "HOST:PORT" or "PORT" -> host, port.
void parse_http(const std::string& spec, app::ServeRequest& r) {
  const auto colon = spec.rfind(':');
  const std::string port = colon == std::string::npos ? spec : spec.substr(colon + 1);
  if (colon != std::string::npos) r.http_host = spec.substr(0, colon);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw CLI::ValidationError("--http", "'" + spec + "' is not HOST:PORT");
  r.http_port = std::stoi(port);
}

std::string read_secret_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot read the password file");
  std::string s;
  std::getline(in, s);
  return s;
}

const cli::OptionNames kOptions = {{"http_port", "--http"}, {"http_host", "--http"}, {"users", "--users"},
                                   {"mqtt_password", "--mqtt-password-file"}, {"limits", "--motionless-s"}};

const memsnav::cli::Registrar reg{"serve", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("serve", "Incident-command server: MQTT telemetry -> incident store -> web page");
  struct Opts {
    std::string broker, http = "127.0.0.1:8080", db, incident, users, mqtt_user = "command-post", mqtt_password_file;
    std::string mqtt_ca, tls_cert, tls_key;
    double motionless_s = 30, silence_s = 5, sigma_limit_m = 10;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--broker", o->broker, "mqtt://HOST:PORT or mqtts://HOST:PORT")->required();
  cmd->add_option("--http", o->http, "HOST:PORT to serve the page and API on (default 127.0.0.1:8080)");
  cmd->add_option("--db", o->db, "incident store (SQLite; created when absent)")->required();
  cmd->add_option("--incident", o->incident, "incident name (topic level)")->required();
  cmd->add_option("--users", o->users, "users file (memsnav user-add); default DB.users");
  cmd->add_option("--mqtt-user", o->mqtt_user, "broker login of the server (default command-post)");
  cmd->add_option("--mqtt-password-file", o->mqtt_password_file, "file whose first line is the broker password");
  cmd->add_option("--mqtt-ca", o->mqtt_ca, "CA certificate of an mqtts:// broker");
  cmd->add_option("--tls-cert", o->tls_cert, "HTTPS certificate (PEM)");
  cmd->add_option("--tls-key", o->tls_key, "HTTPS private key (PEM)");
  cmd->add_option("--motionless-s", o->motionless_s, "still this long -> motionless alarm, s (default 30, NFPA 1982)");
  cmd->add_option("--silence-s", o->silence_s, "no message this long -> lost-contact alarm, s (default 5)");
  cmd->add_option("--sigma-limit", o->sigma_limit_m, "1-sigma position above this -> divergence alarm, m (default 10)");
  cmd->callback([o] {
    app::ServeRequest r;
    r.broker = o->broker;
    parse_http(o->http, r);
    r.db = o->db;
    r.incident = o->incident;
    r.users = o->users.empty() ? std::filesystem::path(o->db + ".users") : std::filesystem::path(o->users);
    r.mqtt_username = o->mqtt_user;
    if (!o->mqtt_password_file.empty()) r.mqtt_password = read_secret_file(o->mqtt_password_file);
    if (!o->mqtt_ca.empty()) r.mqtt_ca_file = o->mqtt_ca;
    if (!o->tls_cert.empty()) r.tls_cert = o->tls_cert;
    if (!o->tls_key.empty()) r.tls_key = o->tls_key;
    r.limits = {o->motionless_s, o->silence_s, o->sigma_limit_m};
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    r.should_stop = [] { return g_stop.load(); };
    const bool tls = r.tls_cert.has_value();
    r.on_ready = [&r, tls](int port) {
      std::cout << "serving incident " << r.incident << " on " << (tls ? "https://" : "http://") << r.http_host << ":"
                << port << "/ (store " << r.db.string() << ")" << std::endl;
    };
    const auto result = cli::run_request(kOptions, [&] { return app::serve(r); });
    std::cout << "stopped: " << result.accepted << " messages stored, " << result.duplicates << " duplicates, "
              << result.rejected << " refused, " << result.alarms_raised << " alarms raised" << std::endl;
  });
}};

const cli::OptionNames kUserAddOptions = {{"name", "NAME"}, {"password", "password (stdin)"}};

const memsnav::cli::Registrar reg_user{"user-add", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("user-add", "Add a login to a `memsnav serve` users file (password on stdin)");
  auto q = std::make_shared<app::UserAddRequest>();
  auto file = std::make_shared<std::string>();
  cmd->add_option("FILE", *file, "users file (created when absent)")->required();
  cmd->add_option("NAME", q->name, "user name; refused when already in the file, unless --replace")->required();
  cmd->add_option("--iterations", q->iterations, "PBKDF2-SHA256 iterations, 1000 .. 10000000 (default 200000)");
  cmd->add_flag("--replace", q->replace, "NAME exists: replace its password (the line is rewritten in place)");
  cmd->callback([q, file] {
    q->file = *file;
    std::getline(std::cin, q->password);
    const auto r = cli::run_request(kUserAddOptions, [&] { return app::user_add(*q); });
    std::cout << (r.replaced ? "replaced the password of user " + q->name + " in " : "added user " + q->name + " to ")
              << *file << std::endl;
  });
}};
}  // namespace
}  // namespace serve_command
