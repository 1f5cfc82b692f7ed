#pragma once
// Alarm rules of the command post (docs/telemetry.md "Alarms raised by the server"), pure: messages and
// the server's steady time in, alarm changes out. `memsnav serve` stores and broadcasts the changes, stamped
// with its wall time. Silence is timed on the steady clock so that a step of the wall clock (NTP, someone
// setting the date) neither holds back a lost-contact alarm nor raises a false one.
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
  double silence_s = 5.0;       ///< no message for this long (server steady time) -> lost_contact, s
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
  /// Accepted messages (recv_steady_ns: when the server received it, on its steady clock, ns from any fixed
  /// origin). States older than the newest seen for the unit (backfill) only refresh contact: alarms follow
  /// the newest state. Motionless is timed on the unit's data time (StateMessage::t_ns), not on the server's.
  std::vector<AlarmChange> on_state(const io::telemetry::StateMessage& m, std::int64_t recv_steady_ns);
  std::vector<AlarmChange> on_event(const io::telemetry::EventMessage& m, std::int64_t recv_steady_ns);
  std::vector<AlarmChange> on_status(const io::telemetry::StatusMessage& m, std::int64_t recv_steady_ns);
  /// Silence check at now_steady_ns (same steady clock; call a few times per second): lost_contact once
  /// more than silence_s have passed since the unit's last contact.
  std::vector<AlarmChange> tick(std::int64_t now_steady_ns);
  /// Active alarms of a unit.
  std::set<std::string> active(const std::string& unit) const;
  /// A restarted server's view from the store: the unit's last contact (on the steady clock:
  /// steady_of_wall_stamp of the stored wall stamp), online flag and active alarms.
  void seed(const std::string& unit, std::int64_t last_contact_steady_ns, bool online,
            const std::set<std::string>& active);

 private:
  struct Unit {
    std::optional<std::int64_t> last_contact_steady_ns;  ///< none: never heard from (no silence to time)
    std::uint64_t newest_seq = 0;
    std::optional<std::int64_t> still_since_t_ns;
    bool stopped = false;   ///< clean stop: silence is expected
    std::set<std::string> active;
  };
  void set(Unit& u, const std::string& unit, const std::string& kind, bool on, const std::string& detail,
           std::vector<AlarmChange>& out);
  void contact(Unit& u, const std::string& unit, std::int64_t recv_steady_ns, std::vector<AlarmChange>& out);
  AlarmLimits limits_;
  std::map<std::string, Unit> units_;
};

/// The steady-clock time of a wall-clock stamp taken before now (a unit's last contact in the store, a
/// message in the journal of a server that was killed): as long before now_steady_ns as the wall clock
/// says, and never after it (a stamp ahead of now_wall_ns, the wall clock having been stepped back since,
/// counts as now). All ns; stamp_wall_ns and now_wall_ns since 1970, now_steady_ns from any origin.
std::int64_t steady_of_wall_stamp(std::int64_t stamp_wall_ns, std::int64_t now_wall_ns, std::int64_t now_steady_ns);

}  // namespace memsnav::app
