#pragma once
// app::serve in-process on its own thread (tests and the incident bench): started in the constructor
// (the HTTP port the server bound, via on_ready), stopped and joined in the destructor.
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "http_client.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/users.hpp"

namespace memsnav::test {

/// A command post for `incident` on `broker_url` kept in `dir`: the store dir/incident.db, the users file
/// dir/users (written here: kChiefUser / kChiefPassword, 1000 PBKDF2 iterations to keep tests fast), any
/// free HTTP port, `mqtt_password` for the broker login "command-post".
inline app::ServeRequest local_serve_request(const std::filesystem::path& dir, const std::string& broker_url,
                                             const std::string& mqtt_password, const std::string& incident = "fire7") {
  std::ofstream(dir / "users") << io::password_line(kChiefUser, kChiefPassword, 1000) << "\n";
  app::ServeRequest req;
  req.broker = broker_url;
  req.incident = incident;
  req.db = dir / "incident.db";
  req.users = dir / "users";
  req.http_port = 0;
  req.mqtt_password = mqtt_password;
  return req;
}

class ServeRunner {
 public:
  /// request: should_stop, on_ready and on_subscribed are set here; http_port 0 picks a free port.
  /// Returns once the server has bound its port and (wait_subscribed) the broker has acknowledged its
  /// subscription: units that publish from then on are not missed (a first start has no broker
  /// session to queue for the server).
  explicit ServeRunner(app::ServeRequest request, bool wait_subscribed = true) : request_(std::move(request)) {
    request_.should_stop = [this] { return stop_.load(); };
    request_.on_subscribed = [this] { subscribed_ = true; };
    std::promise<int> ready;
    auto fut = ready.get_future();
    request_.on_ready = [&ready](int port) { ready.set_value(port); };
    thread_ = std::thread([this] {
      try {
        result_ = app::serve(request_);
      } catch (...) {
        error_ = std::current_exception();
      }
    });
    if (fut.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      // A throwing constructor runs no destructor: a joinable thread left behind would terminate.
      stop_ = true;
      thread_.join();
      if (error_) std::rethrow_exception(error_);
      throw std::runtime_error("serve did not start");
    }
    port_ = fut.get();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (wait_subscribed && !subscribed_ && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (wait_subscribed && !subscribed_) {
      stop_ = true;
      thread_.join();
      throw std::runtime_error("serve started but the broker did not acknowledge its subscription in 10 s");
    }
  }
  ~ServeRunner() {  // never throws: what serve threw is only reported by an explicit stop()
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  ServeRunner(const ServeRunner&) = delete;
  ServeRunner& operator=(const ServeRunner&) = delete;
  /// Stops the server; its counters (rethrows what serve threw).
  app::ServeResult stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    return result_;
  }
  int port() const { return port_; }

 private:
  app::ServeRequest request_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> subscribed_{false};
  std::thread thread_;
  app::ServeResult result_;
  std::exception_ptr error_;
  int port_ = 0;
};

}  // namespace memsnav::test
