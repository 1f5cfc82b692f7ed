#pragma once
// app::serve in-process on its own thread (tests and the incident bench): started in the constructor
// (the HTTP port the server bound, via on_ready), stopped and joined in the destructor.
#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <stdexcept>
#include <thread>
#include <utility>

#include "memsnav/app/serve.hpp"

namespace memsnav::test {

class ServeRunner {
 public:
  /// request: should_stop and on_ready are set here; http_port 0 picks a free port.
  explicit ServeRunner(app::ServeRequest request) : request_(std::move(request)) {
    request_.should_stop = [this] { return stop_.load(); };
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
  std::thread thread_;
  app::ServeResult result_;
  std::exception_ptr error_;
  int port_ = 0;
};

}  // namespace memsnav::test
