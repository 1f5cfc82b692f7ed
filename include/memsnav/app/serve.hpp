#pragma once
// `memsnav serve`: the incident-command server. Subscribes to one incident's telemetry on an MQTT broker
// (docs/telemetry.md), stores every accepted message in the incident store (io/incident_store.hpp),
// raises alarms (app/incident_alarms.hpp) and serves the web page and a JSON API over HTTP(S):
//   GET  /                      the page (embedded at build time from web/; no login needed, no data in it)
//   POST /login                 {"user","password"} (JSON or form) -> session cookie; 401 otherwise
//   POST /logout
//   GET  /api/units             every unit: status, last contact, latest state, active alarms,
//                               missing seqs being asked for, gaps given up                      (login)
//   GET  /api/units/NAME/track  the unit's states in seq order (?after=SEQ&limit=N)              (login)
//   GET  /api/alarms            every alarm raised and cleared                                   (login)
//   GET  /api/stats             accepted / duplicate / refused messages by reason                (login)
//   GET  /api/events            server-sent events: state, event, status, alarm                  (login)
// Every /api request without a valid session gets 401 and no data.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "memsnav/app/incident_alarms.hpp"

namespace memsnav::app {

struct ServeRequest {
  std::string broker;                       ///< "mqtt://HOST:PORT" or "mqtts://HOST:PORT"
  std::string incident;                     ///< incident name (telemetry::valid_name)
  std::filesystem::path db;                 ///< incident store (created when absent); DB.inbox-a/-b next to it
                                            ///< journal what was received but not yet committed
  std::string http_host = "127.0.0.1";      ///< address to listen on
  int http_port = 8080;                     ///< port (0 = any free port, reported through on_ready)
  std::filesystem::path users;              ///< users file (io/users.hpp); required
  std::string mqtt_username = "command-post";
  std::string mqtt_password;
  std::optional<std::filesystem::path> mqtt_ca_file;  ///< CA of an mqtts:// broker
  std::optional<std::filesystem::path> tls_cert, tls_key;  ///< HTTPS (both or neither)
  AlarmLimits limits;
  double commit_interval_s = 0.1;           ///< store transaction length, s
  double session_hours = 12.0;              ///< login lifetime, h
  /// Polled a few times per second; serve returns when it yields true (SIGINT/SIGTERM in the CLI).
  std::function<bool()> should_stop;
  /// Server wall clock, ns since 1970 UTC (empty: the system clock; tests inject one): every time stored,
  /// journalled or shown (receive stamps, alarms raised and cleared, gaps, resend requests).
  std::function<std::int64_t()> wall_clock_ns;
  /// Server steady clock, ns from any fixed origin (empty: std::chrono::steady_clock; tests inject one):
  /// a unit's silence (lost_contact after AlarmLimits::silence_s), the resend requests' grace and retry
  /// times and the logins' lifetime are measured on it, so that a step of the wall clock neither holds
  /// them back nor hurries them.
  std::function<std::int64_t()> steady_clock_ns;
  /// Called once the HTTP port is bound and the broker client started (port: the actual port).
  std::function<void(int http_port)> on_ready;
  /// Called (on the broker client's thread) each time the broker acknowledges the subscription to the
  /// incident's topics, at the first connection and after every reconnect: from then on no unit message
  /// is missed. Messages published before the first one reach the server only if the broker kept a
  /// session for it (a server seen before by this broker, MqttOptions::clean_session false).
  std::function<void()> on_subscribed;
};

struct ServeResult {
  std::uint64_t accepted = 0;     ///< messages stored
  std::uint64_t duplicates = 0;   ///< (unit, seq) already stored
  std::uint64_t rejected = 0;     ///< refused, by reason in `reasons`
  std::map<std::string, std::uint64_t> reasons;
  std::uint64_t alarms_raised = 0;
  std::uint64_t resend_requests = 0;  ///< resend requests published to units (docs/telemetry.md, "Resend")
  std::uint64_t gap_seqs = 0;         ///< seqs given up: the unit said gone, or never answered
};

/// Runs the server until should_stop(). RequestError for a bad request field (broker URL, incident name,
/// TLS pair, missing users file), InputError for a bad users file or store; std::runtime_error when the
/// HTTP port cannot be bound.
ServeResult serve(const ServeRequest& request);

}  // namespace memsnav::app
