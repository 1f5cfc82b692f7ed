// Alarm rules of the command post (include/memsnav/app/incident_alarms.hpp).
#include "memsnav/app/incident_alarms.hpp"

#include <cstdio>

namespace memsnav::app {
namespace {
std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
}  // namespace

AlarmMonitor::AlarmMonitor(AlarmLimits limits) : limits_(limits) {}

void AlarmMonitor::set(Unit& u, const std::string& unit, const std::string& kind, bool on, const std::string& detail,
                       std::vector<AlarmChange>& out) {
  const bool was = u.active.count(kind) > 0;
  if (was == on) return;
  if (on) u.active.insert(kind);
  else u.active.erase(kind);
  out.push_back({unit, kind, on, detail});
}

void AlarmMonitor::contact(Unit& u, const std::string& unit, std::int64_t recv_steady_ns,
                           std::vector<AlarmChange>& out) {
  if (!u.last_contact_steady_ns || recv_steady_ns > *u.last_contact_steady_ns)
    u.last_contact_steady_ns = recv_steady_ns;
  u.stopped = false;
  set(u, unit, "lost_contact", false, "contact again", out);
}

std::vector<AlarmChange> AlarmMonitor::on_state(const io::telemetry::StateMessage& m, std::int64_t recv_steady_ns) {
  std::vector<AlarmChange> out;
  Unit& u = units_[m.unit];
  contact(u, m.unit, recv_steady_ns, out);
  if (m.seq <= u.newest_seq) return out;
  u.newest_seq = m.seq;
  if (m.still) {
    if (!u.still_since_t_ns) u.still_since_t_ns = m.t_ns;
    const double still_s = static_cast<double>(m.t_ns - *u.still_since_t_ns) * 1e-9;
    if (still_s >= limits_.motionless_s) set(u, m.unit, "motionless", true, "no motion for " + fixed1(still_s) + " s", out);
  } else {
    u.still_since_t_ns.reset();
    set(u, m.unit, "motionless", false, "moving", out);
  }
  const auto e = io::telemetry::ellipse_1sigma(m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]);
  if (e.a_m > limits_.sigma_limit_m)
    set(u, m.unit, "divergence", true, "position 1-sigma " + fixed1(e.a_m) + " m above " + fixed1(limits_.sigma_limit_m) + " m", out);
  else
    set(u, m.unit, "divergence", false, "position 1-sigma " + fixed1(e.a_m) + " m", out);
  return out;
}

std::vector<AlarmChange> AlarmMonitor::on_event(const io::telemetry::EventMessage& m, std::int64_t recv_steady_ns) {
  std::vector<AlarmChange> out;
  Unit& u = units_[m.unit];
  contact(u, m.unit, recv_steady_ns, out);
  if (const auto a = io::telemetry::unit_alarm(m)) {
    set(u, m.unit, a->name, a->active, a->active ? "raised by the unit" : "cleared by the unit", out);
  } else if (m.kind == "stop") {
    u.stopped = true;
  }
  return out;
}

std::vector<AlarmChange> AlarmMonitor::on_status(const io::telemetry::StatusMessage& m, std::int64_t recv_steady_ns) {
  std::vector<AlarmChange> out;
  Unit& u = units_[m.unit];
  if (m.online) {
    contact(u, m.unit, recv_steady_ns, out);
  } else if (m.reason == "stop") {
    u.stopped = true;
  } else {
    set(u, m.unit, "lost_contact", true, "the broker reported the unit gone (last will)", out);
  }
  return out;
}

std::vector<AlarmChange> AlarmMonitor::tick(std::int64_t now_steady_ns) {
  std::vector<AlarmChange> out;
  for (auto& [name, u] : units_) {
    if (u.stopped || !u.last_contact_steady_ns) continue;
    const double silent_s = static_cast<double>(now_steady_ns - *u.last_contact_steady_ns) * 1e-9;
    if (silent_s > limits_.silence_s) set(u, name, "lost_contact", true, "silent for " + fixed1(silent_s) + " s", out);
  }
  return out;
}

std::set<std::string> AlarmMonitor::active(const std::string& unit) const {
  const auto it = units_.find(unit);
  return it == units_.end() ? std::set<std::string>{} : it->second.active;
}

void AlarmMonitor::seed(const std::string& unit, std::int64_t last_contact_steady_ns, bool online,
                        const std::set<std::string>& active) {
  Unit& u = units_[unit];
  u.last_contact_steady_ns = last_contact_steady_ns;
  u.stopped = !online && active.count("lost_contact") == 0;
  u.active = active;
}

std::int64_t steady_of_wall_stamp(std::int64_t stamp_wall_ns, std::int64_t now_wall_ns, std::int64_t now_steady_ns) {
  return stamp_wall_ns >= now_wall_ns ? now_steady_ns : now_steady_ns - (now_wall_ns - stamp_wall_ns);
}

}  // namespace memsnav::app
