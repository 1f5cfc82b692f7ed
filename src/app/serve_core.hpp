#pragma once
// What the ingest loop and the HTTP handlers of `memsnav serve` share (src/app/serve.cpp,
// serve_http.cpp): the store, the live event hub for server-sent events, sessions and counters.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/app/incident_alarms.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/incident_store.hpp"
#include "memsnav/io/users.hpp"
#include "serve_resend.hpp"

namespace memsnav::app::detail {

/// Recent live frames ("event: X\ndata: {...}\n\n") with increasing ids; SSE clients follow it.
class EventHub {
 public:
  void push(const std::string& event, const std::string& data_json);
  /// Frames with id > after (at most the ring); waits up to timeout when there are none. after is
  /// advanced to the newest id returned.
  std::vector<std::string> wait(std::uint64_t& after, std::chrono::milliseconds timeout);
  std::uint64_t newest() const;
  void close();
  bool closed() const;

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::pair<std::uint64_t, std::string>> ring_;
  std::uint64_t next_ = 1;
  bool closed_ = false;
};

/// Login sessions (random 256-bit tokens in a cookie), timed on the server's steady clock
/// (ServeRequest::steady_clock_ns: a step of the wall clock neither ends nor extends a login).
class Sessions {
 public:
  /// hours: lifetime of a login; steady_ns: ns from any fixed origin.
  Sessions(double hours, std::function<std::int64_t()> steady_ns)
      : lifetime_ns_(static_cast<std::int64_t>(hours * 3600.0 * 1e9)), steady_ns_(std::move(steady_ns)) {}
  std::string create(const std::string& user);
  bool valid(const std::string& token);
  void remove(const std::string& token);

 private:
  std::mutex mu_;
  std::int64_t lifetime_ns_;
  std::function<std::int64_t()> steady_ns_;
  std::map<std::string, std::pair<std::string, std::int64_t>> tokens_;  ///< token -> (user, expiry ns)
};

struct ServeCore {
  ServeCore(const ServeRequest& r, io::UsersFile u)
      : request(r), store(r.db, r.incident), users(std::move(u)), sessions(r.session_hours, steady_clock(r)) {}
  /// The request's steady clock, or std::chrono::steady_clock when it has none (ns).
  static std::function<std::int64_t()> steady_clock(const ServeRequest& r);
  const ServeRequest& request;
  io::IncidentStore store;
  io::UsersFile users;
  Sessions sessions;
  EventHub hub;
  std::mutex counters_mu;
  ServeResult counters;
  std::atomic<std::uint64_t> overflow{0};  ///< messages dropped because ingest fell behind
  std::atomic<bool> broker_connected{false};
  std::atomic<bool> broker_subscribed{false};  // the broker acknowledged the incident's subscription (SUBACK)
  std::atomic<int> broker_refused{-1};
  std::mutex resend_mu;
  std::map<std::string, ResendPlanner::View> resend;  ///< per unit, after every batch (the API's "missing")
};

/// JSON of one stored state (the /api/units "latest" and the SSE "state" frame).
std::string state_json(const io::StoredState& s);

/// Runs the HTTP(S) server on its own threads; stop() ends it.
class HttpFrontEnd {
 public:
  explicit HttpFrontEnd(ServeCore& core);
  ~HttpFrontEnd();
  /// Binds (RequestError "http_port" when impossible) and starts serving; returns the port.
  int start();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace memsnav::app::detail
