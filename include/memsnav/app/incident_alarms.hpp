#pragma once
// Alarm rules of the command post (docs/telemetry.md "Alarms raised by the server"), pure: messages and
// the server's wall time in, alarm changes out. `memsnav serve` stores and broadcasts the changes.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "memsnav/io/telemetry.hpp"

namespace memsnav::app {

struct AlarmLimits {
  double motionless_s = 30.0;   ///< still this long (unit data time) -> motionless (NFPA 1982 PASS), s
  double silence_s = 5.0;       ///< no message for this long (server wall time) -> lost_contact, s
  double sigma_limit_m = 10.0;  ///< 1-sigma semi-major axis above this -> divergence, m
};

struct AlarmChange {
  std::string unit, kind;   ///< kind: motionless | lost_contact | divergence | a unit's own alarm name
  bool active = false;      ///< raised (true) or cleared (false)
  std::string detail;       ///< why, for people ("still for 30.0 s")
};

class AlarmMonitor {
 public:
  explicit AlarmMonitor(AlarmLimits limits = {});
  /// Accepted messages (recv_ns: server wall clock, ns since 1970). States older than the newest seen
  /// for the unit (backfill) only refresh contact: alarms follow the newest state.
  std::vector<AlarmChange> on_state(const io::telemetry::StateMessage& m, std::int64_t recv_ns);
  std::vector<AlarmChange> on_event(const io::telemetry::EventMessage& m, std::int64_t recv_ns);
  std::vector<AlarmChange> on_status(const io::telemetry::StatusMessage& m, std::int64_t recv_ns);
  /// Silence check at now_ns (call a few times per second).
  std::vector<AlarmChange> tick(std::int64_t now_ns);
  /// Active alarms of a unit.
  std::set<std::string> active(const std::string& unit) const;
  /// A restarted server's view from the store: the unit's last contact, online flag and active alarms.
  void seed(const std::string& unit, std::int64_t last_recv_ns, bool online, const std::set<std::string>& active);

 private:
  struct Unit {
    std::int64_t last_recv_ns = 0;
    std::uint64_t newest_seq = 0;
    std::optional<std::int64_t> still_since_t_ns;
    bool stopped = false;   ///< clean stop: silence is expected
    std::set<std::string> active;
  };
  void set(Unit& u, const std::string& unit, const std::string& kind, bool on, const std::string& detail,
           std::vector<AlarmChange>& out);
  void contact(Unit& u, const std::string& unit, std::int64_t recv_ns, std::vector<AlarmChange>& out);
  AlarmLimits limits_;
  std::map<std::string, Unit> units_;
};

}  // namespace memsnav::app
