// Telemetry payload encode/decode (docs/telemetry.md). Decoding never throws: every refusal is a Reject.
#include "memsnav/io/telemetry.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace memsnav::io::telemetry {
namespace {

using nlohmann::json;

constexpr std::array<std::string_view, kRejectCount> kRejectNames = {
    "none", "bad_topic", "oversize", "malformed", "wrong_schema", "missing_field",
    "bad_type", "not_finite", "bad_value", "unit_mismatch", "duplicate"};

constexpr std::array<std::string_view, 7> kEventKinds = {"start", "stop", "recalibrate", "alarm",
                                                         "still_start", "still_end", "note"};

// A refusal while reading one object: thrown inside the decoder only, caught at its boundary.
struct Refusal {
  Reject reason;
  std::string detail;
};

const json& need(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw Refusal{Reject::missing_field, key};
  return *it;
}

double get_number(const json& j, const char* key) {
  const json& v = need(j, key);
  if (!v.is_number()) throw Refusal{v.is_null() ? Reject::not_finite : Reject::bad_type, key};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Refusal{Reject::not_finite, key};
  return d;
}

std::optional<double> get_optional_number(const json& j, const char* key) {
  if (!j.contains(key)) return std::nullopt;
  return get_number(j, key);
}

std::int64_t get_int(const json& j, const char* key) {
  const json& v = need(j, key);
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw Refusal{Reject::not_finite, key};
    return static_cast<std::int64_t>(v.get<std::uint64_t>());
  }
  if (!v.is_number_integer()) throw Refusal{Reject::bad_type, key};
  return v.get<std::int64_t>();
}

std::string get_string(const json& j, const char* key) {
  const json& v = need(j, key);
  if (!v.is_string()) throw Refusal{Reject::bad_type, key};
  return v.get<std::string>();
}

bool get_bool(const json& j, const char* key) {
  const json& v = need(j, key);
  if (!v.is_boolean()) throw Refusal{Reject::bad_type, key};
  return v.get<bool>();
}

void get_vec3(const json& j, const char* key, double out[3]) {
  const json& v = need(j, key);
  if (!v.is_array() || v.size() != 3) throw Refusal{Reject::bad_type, key};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number()) throw Refusal{v[i].is_null() ? Reject::not_finite : Reject::bad_type, key};
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i])) throw Refusal{Reject::not_finite, key};
  }
}

constexpr std::uint64_t kMaxSeq = std::uint64_t{1} << 53;  // 1-based, exact in JavaScript

std::uint64_t seq_value(const json& v, const char* key) {
  if (!v.is_number_unsigned()) throw Refusal{v.is_number_integer() ? Reject::bad_value : Reject::bad_type, key};
  const auto s = v.get<std::uint64_t>();
  if (s == 0 || s > kMaxSeq) throw Refusal{Reject::bad_value, key};
  return s;
}

std::vector<SeqRange> get_ranges(const json& j) {
  const json& v = need(j, "ranges");
  if (!v.is_array()) throw Refusal{Reject::bad_type, "ranges"};
  if (v.empty() || v.size() > kMaxResendRanges) throw Refusal{Reject::bad_value, "ranges"};
  std::vector<SeqRange> out;
  for (const auto& r : v) {
    if (!r.is_array() || r.size() != 2) throw Refusal{Reject::bad_type, "ranges"};
    SeqRange q{seq_value(r[0], "ranges"), seq_value(r[1], "ranges")};
    if (q.from > q.to) throw Refusal{Reject::bad_value, "ranges"};
    out.push_back(q);
  }
  return out;
}

json ranges_json(const std::vector<SeqRange>& ranges) {
  if (ranges.empty() || ranges.size() > kMaxResendRanges)
    throw std::invalid_argument("telemetry: 1.." + std::to_string(kMaxResendRanges) + " seq ranges per message");
  json out = json::array();
  for (const auto& r : ranges) {
    if (r.from == 0 || r.from > r.to || r.to > kMaxSeq) throw std::invalid_argument("telemetry: bad seq range");
    out.push_back({r.from, r.to});
  }
  return out;
}

std::uint64_t get_seq(const json& j) { return seq_value(need(j, "seq"), "seq"); }

// Size, JSON object, schema and unit: the common head of every decoder.
json open_payload(std::string_view payload, std::string_view topic_unit) {
  if (payload.size() > kMaxPayloadBytes) throw Refusal{Reject::oversize, std::to_string(payload.size()) + " bytes"};
  json j = json::parse(payload.begin(), payload.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw Refusal{Reject::malformed, "not a JSON object"};
  const auto it = j.find("schema");
  if (it == j.end() || !it->is_number_integer() || it->get<std::int64_t>() != kSchemaVersion)
    throw Refusal{Reject::wrong_schema, "schema"};
  const std::string unit = get_string(j, "unit");
  if (!valid_name(unit)) throw Refusal{Reject::bad_value, "unit"};
  if (unit != topic_unit) throw Refusal{Reject::unit_mismatch, "unit"};
  return j;
}

template <class T, class Fn>
Decoded<T> guarded(Fn&& fn) {
  Decoded<T> d;
  try {
    d.value = fn();
  } catch (const Refusal& r) {
    d.reason = r.reason;
    d.detail = r.detail;
  } catch (const json::exception& e) {  // defensive: a type the checks above missed
    d.reason = Reject::bad_type;
    d.detail = e.what();
  }
  return d;
}

bool finite3(const double v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

void check_name(const std::string& name, const char* what) {
  if (!valid_name(name)) throw std::invalid_argument(std::string("telemetry: invalid ") + what + " name '" + name + "'");
}

}  // namespace

std::string_view channel_name(Channel c) {
  switch (c) {
    case Channel::state: return "state";
    case Channel::event: return "event";
    case Channel::status: return "status";
    case Channel::resend: return "resend";
    case Channel::gone: return "gone";
  }
  return "state";
}

std::string_view reject_name(Reject r) { return kRejectNames[static_cast<std::size_t>(r)]; }

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

bool known_event_kind(std::string_view kind) {
  for (const auto k : kEventKinds)
    if (k == kind) return true;
  return false;
}

std::string topic(const std::string& incident, const std::string& unit, Channel channel) {
  check_name(incident, "incident");
  check_name(unit, "unit");
  return std::string(kTopicRoot) + "/" + incident + "/" + unit + "/" + std::string(channel_name(channel));
}

std::string incident_filter(const std::string& incident) {
  check_name(incident, "incident");
  return std::string(kTopicRoot) + "/" + incident + "/+/+";
}

std::optional<Topic> parse_topic(std::string_view t) {
  const std::string root = std::string(kTopicRoot) + "/";
  if (t.substr(0, root.size()) != root) return std::nullopt;
  t.remove_prefix(root.size());
  std::string_view parts[3];
  for (int i = 0; i < 3; ++i) {
    const auto slash = t.find('/');
    if (i < 2) {
      if (slash == std::string_view::npos) return std::nullopt;
      parts[i] = t.substr(0, slash);
      t.remove_prefix(slash + 1);
    } else {
      if (slash != std::string_view::npos) return std::nullopt;
      parts[i] = t;
    }
  }
  if (!valid_name(parts[0]) || !valid_name(parts[1])) return std::nullopt;
  Topic out{std::string(parts[0]), std::string(parts[1]), Channel::state};
  if (parts[2] == "state") out.channel = Channel::state;
  else if (parts[2] == "event") out.channel = Channel::event;
  else if (parts[2] == "status") out.channel = Channel::status;
  else if (parts[2] == "resend") out.channel = Channel::resend;
  else if (parts[2] == "gone") out.channel = Channel::gone;
  else return std::nullopt;
  return out;
}

Ellipse ellipse_1sigma(double xx, double xy, double yy) {
  if (!std::isfinite(xx) || !std::isfinite(xy) || !std::isfinite(yy))
    throw std::invalid_argument("ellipse_1sigma: covariance not finite");
  const double mean = 0.5 * (xx + yy), diff = 0.5 * (xx - yy);
  const double r = std::hypot(diff, xy);
  const double l1 = mean + r, l2 = mean - r;
  const double tol = 1e-9 * std::max(1.0, std::abs(mean));
  if (xx < -tol || yy < -tol || l2 < -tol) throw std::invalid_argument("ellipse_1sigma: covariance not positive semi-definite");
  Ellipse e;
  e.a_m = std::sqrt(std::max(l1, 0.0));
  e.b_m = std::sqrt(std::max(l2, 0.0));
  // Angle of the major eigenvector from x toward y; with y clockwise of x (n frame) this is clockwise.
  double ang = 0.5 * std::atan2(2.0 * xy, xx - yy) * 180.0 / 3.14159265358979323846;
  if (ang < 0) ang += 180.0;
  if (ang >= 180.0) ang -= 180.0;
  e.angle_deg = ang;
  return e;
}

std::string encode(const StateMessage& m) {
  check_name(m.unit, "unit");
  if (m.seq == 0) throw std::invalid_argument("telemetry: seq starts at 1");
  if (!finite3(m.p_nb_n) || !finite3(m.v_nb_n) || !finite3(m.cov_xy_m2) || !std::isfinite(m.heading_deg))
    throw std::invalid_argument("telemetry: state of unit '" + m.unit + "' is not finite");
  const Ellipse e = ellipse_1sigma(m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]);
  json j = {{"schema", kSchemaVersion}, {"unit", m.unit}, {"seq", m.seq}, {"t_ns", m.t_ns}, {"wall_ns", m.wall_ns},
            {"p_nb_n", {m.p_nb_n[0], m.p_nb_n[1], m.p_nb_n[2]}}, {"v_nb_n", {m.v_nb_n[0], m.v_nb_n[1], m.v_nb_n[2]}},
            {"heading_deg", m.heading_deg}, {"cov_xy_m2", {m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]}},
            {"ellipse", {{"a_m", e.a_m}, {"b_m", e.b_m}, {"angle_deg", e.angle_deg}}}, {"still", m.still}};
  if (m.battery_frac) {
    if (!std::isfinite(*m.battery_frac) || *m.battery_frac < 0 || *m.battery_frac > 1)
      throw std::invalid_argument("telemetry: battery_frac outside 0..1");
    j["battery_frac"] = *m.battery_frac;
  }
  if (m.link_dbm) {
    if (!std::isfinite(*m.link_dbm)) throw std::invalid_argument("telemetry: link_dbm not finite");
    j["link_dbm"] = *m.link_dbm;
  }
  if (!m.navigator.empty()) j["navigator"] = m.navigator;
  return j.dump();
}

std::string encode(const EventMessage& m) {
  check_name(m.unit, "unit");
  if (m.seq == 0) throw std::invalid_argument("telemetry: seq starts at 1");
  if (!known_event_kind(m.kind)) throw std::invalid_argument("telemetry: unknown event kind '" + m.kind + "'");
  if (!m.detail.is_object()) throw std::invalid_argument("telemetry: event detail must be a JSON object");
  json j = {{"schema", kSchemaVersion}, {"unit", m.unit}, {"seq", m.seq}, {"t_ns", m.t_ns},
            {"wall_ns", m.wall_ns}, {"kind", m.kind}, {"detail", m.detail}};
  std::string s = j.dump();
  if (s.size() > kMaxPayloadBytes) throw std::invalid_argument("telemetry: event payload above the size limit");
  return s;
}

std::string encode(const StatusMessage& m) {
  check_name(m.unit, "unit");
  json j = {{"schema", kSchemaVersion}, {"unit", m.unit}, {"status", m.online ? "online" : "offline"},
            {"wall_ns", m.wall_ns}};
  if (!m.reason.empty()) j["reason"] = m.reason;
  if (m.last_seq) {
    if (*m.last_seq > kMaxSeq) throw std::invalid_argument("telemetry: last_seq above 2^53");
    j["last_seq"] = *m.last_seq;
  }
  return j.dump();
}

std::string encode(const ResendRequest& m) {
  check_name(m.unit, "unit");
  return json{{"schema", kSchemaVersion}, {"unit", m.unit}, {"ranges", ranges_json(m.ranges)}, {"wall_ns", m.wall_ns}}
      .dump();
}

std::string encode(const GoneMessage& m) {
  check_name(m.unit, "unit");
  return json{{"schema", kSchemaVersion}, {"unit", m.unit}, {"ranges", ranges_json(m.ranges)}, {"wall_ns", m.wall_ns}}
      .dump();
}

Decoded<StateMessage> decode_state(std::string_view payload, std::string_view topic_unit) {
  return guarded<StateMessage>([&] {
    const json j = open_payload(payload, topic_unit);
    StateMessage m;
    m.unit = get_string(j, "unit");
    m.seq = get_seq(j);
    m.t_ns = get_int(j, "t_ns");
    m.wall_ns = get_int(j, "wall_ns");
    get_vec3(j, "p_nb_n", m.p_nb_n);
    get_vec3(j, "v_nb_n", m.v_nb_n);
    m.heading_deg = get_number(j, "heading_deg");
    get_vec3(j, "cov_xy_m2", m.cov_xy_m2);
    try {
      (void)ellipse_1sigma(m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]);
    } catch (const std::invalid_argument&) {
      throw Refusal{Reject::bad_value, "cov_xy_m2"};
    }
    m.still = get_bool(j, "still");
    m.battery_frac = get_optional_number(j, "battery_frac");
    if (m.battery_frac && (*m.battery_frac < 0 || *m.battery_frac > 1)) throw Refusal{Reject::bad_value, "battery_frac"};
    m.link_dbm = get_optional_number(j, "link_dbm");
    if (j.contains("navigator")) {
      m.navigator = get_string(j, "navigator");
      if (m.navigator.size() > kMaxNameLength) throw Refusal{Reject::bad_value, "navigator"};
    }
    return m;
  });
}

Decoded<EventMessage> decode_event(std::string_view payload, std::string_view topic_unit) {
  return guarded<EventMessage>([&] {
    const json j = open_payload(payload, topic_unit);
    EventMessage m;
    m.unit = get_string(j, "unit");
    m.seq = get_seq(j);
    m.t_ns = get_int(j, "t_ns");
    m.wall_ns = get_int(j, "wall_ns");
    m.kind = get_string(j, "kind");
    if (!valid_name(m.kind)) throw Refusal{Reject::bad_value, "kind"};
    const json& d = need(j, "detail");
    if (!d.is_object()) throw Refusal{Reject::bad_type, "detail"};
    m.detail = d;
    return m;
  });
}

Decoded<StatusMessage> decode_status(std::string_view payload, std::string_view topic_unit) {
  return guarded<StatusMessage>([&] {
    const json j = open_payload(payload, topic_unit);
    StatusMessage m;
    m.unit = get_string(j, "unit");
    const std::string s = get_string(j, "status");
    if (s == "online") m.online = true;
    else if (s == "offline") m.online = false;
    else throw Refusal{Reject::bad_value, "status"};
    m.wall_ns = get_int(j, "wall_ns");
    if (j.contains("reason")) {
      m.reason = get_string(j, "reason");
      if (m.reason.size() > kMaxNameLength) throw Refusal{Reject::bad_value, "reason"};
    }
    if (j.contains("last_seq")) {
      const json& v = j.at("last_seq");
      if (!v.is_number_unsigned()) throw Refusal{v.is_number_integer() ? Reject::bad_value : Reject::bad_type, "last_seq"};
      m.last_seq = v.get<std::uint64_t>();
      if (*m.last_seq > kMaxSeq) throw Refusal{Reject::bad_value, "last_seq"};
    }
    return m;
  });
}

Decoded<ResendRequest> decode_resend(std::string_view payload, std::string_view topic_unit) {
  return guarded<ResendRequest>([&] {
    const json j = open_payload(payload, topic_unit);
    return ResendRequest{get_string(j, "unit"), get_ranges(j), get_int(j, "wall_ns")};
  });
}

Decoded<GoneMessage> decode_gone(std::string_view payload, std::string_view topic_unit) {
  return guarded<GoneMessage>([&] {
    const json j = open_payload(payload, topic_unit);
    return GoneMessage{get_string(j, "unit"), get_ranges(j), get_int(j, "wall_ns")};
  });
}

std::optional<UnitAlarm> unit_alarm(const EventMessage& m) {
  if (m.kind != "alarm" || !m.detail.is_object()) return std::nullopt;
  const auto name = m.detail.find("alarm");
  if (name == m.detail.end() || !name->is_string() || !valid_name(name->get<std::string>())) return std::nullopt;
  UnitAlarm a{name->get<std::string>(), true};
  const auto act = m.detail.find("active");
  if (act != m.detail.end() && act->is_boolean()) a.active = act->get<bool>();
  return a;
}

Incoming decode(std::string_view topic_text, std::string_view payload, std::string_view incident) {
  Incoming in;
  const auto t = parse_topic(topic_text);
  if (!t || t->incident != incident) {
    in.reason = Reject::bad_topic;
    in.detail = std::string(topic_text.substr(0, 200));
    return in;
  }
  in.topic = *t;
  in.unit_hint = t->unit;
  auto take = [&in](auto&& d, auto& slot) {
    if (d) slot = std::move(*d.value);
    in.reason = d.reason;
    in.detail = std::move(d.detail);
  };
  switch (t->channel) {
    case Channel::state: take(decode_state(payload, t->unit), in.state); break;
    case Channel::event: take(decode_event(payload, t->unit), in.event); break;
    case Channel::status: take(decode_status(payload, t->unit), in.status); break;
    case Channel::resend: take(decode_resend(payload, t->unit), in.resend); break;
    case Channel::gone: take(decode_gone(payload, t->unit), in.gone); break;
  }
  return in;
}

}  // namespace memsnav::io::telemetry
