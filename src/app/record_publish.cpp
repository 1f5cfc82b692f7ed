#include "record_publish.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/core/error.hpp"
#include "memsnav/io/telemetry.hpp"

namespace memsnav::app::detail {

namespace {

std::string first_line(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw RequestError("publish.password_file", "cannot read " + p.string());
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) throw RequestError("publish.password_file", p.string() + ": the first line (the password) is empty");
  return line;
}

// The run store as the unit's archive: writes every message as an event, reads them back by seq.
void use_run_store(io::UnitPublisher::Options& o, io::RunStoreWriter& store) {
  o.on_produced = [&store](const io::ProducedMessage& m) {
    const char* channel = m.channel == io::telemetry::Channel::event ? "event" : "state";
    try {
      store.add_event(io::RunEvent{m.t_ns, kTelemetryRunEvent,
                                   std::string(R"({"channel":")") + channel + R"(","payload":)" + m.payload +
                                       R"(,"seq":)" + std::to_string(m.seq) + "}"});
    } catch (const std::exception&) {
      // the run store already closed or failed: the message stays in the in-memory history only
    }
  };
  o.archive = [path = store.path()](std::uint64_t from, std::uint64_t to)
      -> std::optional<std::vector<io::ProducedMessage>> {
    std::vector<io::RunEvent> events;
    try {
      events = io::read_run_events(path, kTelemetryRunEvent, from, to);
    } catch (const std::exception&) {
      return std::nullopt;  // not readable now (not "gone": the server asks again)
    }
    std::vector<io::ProducedMessage> out;
    for (const auto& e : events) {
      const auto j = nlohmann::json::parse(e.detail_json, nullptr, false);
      if (!j.is_object() || !j.contains("payload") || !j["payload"].is_object() || !j.value("seq", nlohmann::json()).is_number_unsigned())
        continue;
      const auto channel = j.value("channel", "") == "event" ? io::telemetry::Channel::event : io::telemetry::Channel::state;
      out.push_back({j["seq"].get<std::uint64_t>(), channel, e.t_ns, j["payload"].dump()});
    }
    return out;
  };
}

}  // namespace

std::unique_ptr<io::UnitPublisher> open_publisher(const PublishRequest& q, const std::string& method,
                                                  io::RunStoreWriter* run_store) {
  namespace tm = io::telemetry;
  if (!tm::valid_name(q.unit))
    throw RequestError("publish.unit", "'" + q.unit + "' is not a unit name (1-64 of A-Z a-z 0-9 _ . -)");
  if (!tm::valid_name(q.incident))
    throw RequestError("publish.incident", "'" + q.incident + "' is not an incident id (1-64 of A-Z a-z 0-9 _ . -)");
  if (!std::isfinite(q.rate_hz) || q.rate_hz < 0.0) throw RequestError("publish.rate_hz", "must be >= 0 Hz");
  if (!std::isfinite(q.linger_s) || q.linger_s < 0.0) throw RequestError("publish.linger_s", "must be >= 0 s");
  io::BrokerUrl url;
  try {
    url = io::parse_broker_url(q.broker_url, "publish.broker_url");
  } catch (const InputError& e) {
    throw RequestError("publish.broker_url", e.message());
  }
  io::MqttOptions m;
  m.username = q.username.empty() ? q.unit : q.username;
  if (q.password_file) m.password = first_line(*q.password_file);
  if (q.ca_file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*q.ca_file, ec))
      throw RequestError("publish.ca_file", q.ca_file->string() + " is not a readable file");
    m.ca_file = *q.ca_file;
  }
  io::UnitPublisher::Options o;
  o.incident = q.incident;
  o.unit = q.unit;
  o.navigator = method == "none" ? "" : method;
  o.rate_hz = q.rate_hz;
  o.history_capacity = run_store ? kHistoryMessagesWithRunStore : kHistoryMessages;
  if (run_store) use_run_store(o, *run_store);
  return std::make_unique<io::UnitPublisher>(url, m, o);
}

void attach_publisher(RecordHooks& h, io::UnitPublisher& pub, bool navigating) {
  auto prev_state = h.on_state;
  h.on_state = [prev_state, &pub, navigating](const RecordState& s) {
    if (prev_state) prev_state(s);
    if (!navigating) return;
    io::UnitTelemetryState t;  // before gathering (no position yet) the unit is at the entry point, n's origin
    t.t_ns = s.t_ns;
    if (s.position) {
      t.p_nb_n[0] = s.position->x_m;
      t.p_nb_n[1] = s.position->y_m;
      t.v_nb_n[0] = s.position->vx_mps;
      t.v_nb_n[1] = s.position->vy_mps;
      t.heading_deg = s.position->heading_deg;
      // A navigator without a covariance (legacy, planar, pdr) publishes zeros: "not estimated"
      // (docs/telemetry.md); the page then draws no ellipse.
      if (s.position->cov_xy_m2)
        for (std::size_t i = 0; i < 3; ++i) t.cov_xy_m2[i] = (*s.position->cov_xy_m2)[i];
    }
    // The unit is known to be still while the run flow calibrates (report 5.2.1: the user holds it
    // still), and whenever the navigator's own zero-velocity decision says so.
    t.still = s.state == run::State::CalibratingGyro || s.state == run::State::CalibratingAccelerometers ||
              (s.position && s.position->still);
    pub.on_state(t);
  };
  auto prev_event = h.on_event;
  h.on_event = [prev_event, &pub](const io::RunEvent& e) {
    if (prev_event) prev_event(e);
    if (!io::telemetry::known_event_kind(e.kind)) return;
    auto detail = nlohmann::json::parse(e.detail_json, nullptr, false);
    if (!detail.is_object()) detail = nlohmann::json::object();
    try {
      pub.on_event(e.t_ns, e.kind, detail);
    } catch (const std::invalid_argument&) {
      // a detail the telemetry encoder refuses (not finite): the event stays in the run store only
    }
  };
}

void attach_publisher(RunSessionHooks& h, io::UnitPublisher& pub) {
  RecordHooks rec;  // the one mapping of states and events onto telemetry
  attach_publisher(rec, pub);
  auto prev_state = h.state;
  h.state = [prev_state, to_telemetry = rec.on_state](const RecordState& s) {
    if (prev_state) prev_state(s);
    to_telemetry(s);
  };
  auto prev_transition = h.transition;
  h.transition = [prev_transition, to_telemetry = rec.on_event](const run::Transition& t) {
    if (prev_transition) prev_transition(t);
    nlohmann::json detail = {{"from", run::state_name(t.from)}, {"to", run::state_name(t.to)}, {"frames", t.frames}};
    if (!t.reason.empty()) detail["reason"] = t.reason;
    std::string kind;
    if (t.event == run::Event::Start) kind = "start";
    else if (t.event == run::Event::Recalibrate) kind = "recalibrate";
    else if (t.to == run::State::Processing) kind = "stop";  // Stop, target reached, end of source
    if (!kind.empty()) to_telemetry(io::RunEvent{t.t_ns.value_or(0), kind, detail.dump()});
  };
}

RecordResult::Published finish_publisher(io::UnitPublisher& pub, const PublishRequest& q) {
  pub.stop(std::chrono::milliseconds(static_cast<long long>(std::llround(q.linger_s * 1000.0))));
  const auto c = pub.counters();
  RecordResult::Published r;
  r.produced = c.produced;
  r.acknowledged = c.acknowledged;
  r.pending = c.pending;
  r.resent = c.resent;
  r.dropped = c.dropped;
  r.reconnects = c.reconnects;
  return r;
}

}  // namespace memsnav::app::detail
