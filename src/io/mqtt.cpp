// libmosquitto wrapper and the unit publisher (include/memsnav/io/mqtt.hpp, docs/telemetry.md).
#include "memsnav/io/mqtt.hpp"

#include <mosquitto.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <vector>

#include "memsnav/core/error.hpp"

namespace memsnav::io {
namespace {

void init_library() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

std::int64_t system_wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

BrokerUrl parse_broker_url(const std::string& url, const std::string& field) {
  BrokerUrl b;
  std::string rest;
  if (url.rfind("mqtt://", 0) == 0) {
    rest = url.substr(7);
  } else if (url.rfind("mqtts://", 0) == 0) {
    rest = url.substr(8);
    b.tls = true;
    b.port = 8883;
  } else {
    throw InputError("<broker>", 0, field, "'" + url + "' is not mqtt://HOST[:PORT] or mqtts://HOST[:PORT]");
  }
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.rfind(':');
  std::string host = rest;
  if (colon != std::string::npos) {
    host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1);
    int p = 0;
    bool ok = !port.empty() && port.size() <= 5;
    for (const char c : port) ok = ok && c >= '0' && c <= '9';
    if (ok) p = std::stoi(port);
    if (!ok || p < 1 || p > 65535) throw InputError("<broker>", 0, field, "port '" + port + "' is not 1..65535");
    b.port = p;
  }
  if (host.empty() || host.find('/') != std::string::npos)
    throw InputError("<broker>", 0, field, "'" + url + "' has no host");
  b.host = host;
  return b;
}

// ---------------------------------------------------------------------------------------------------
struct MqttClient::Impl {
  BrokerUrl broker;
  MqttOptions options;
  Callbacks callbacks;
  mosquitto* mosq = nullptr;
  std::atomic<bool> connected{false};
  bool started = false;
  std::mutex life;  // start/stop

  static Impl& self(void* obj) { return *static_cast<Impl*>(obj); }
  static void on_connect(mosquitto*, void* obj, int rc) {
    Impl& s = self(obj);
    if (rc == 0) {
      s.connected = true;
      if (s.callbacks.on_connect) s.callbacks.on_connect();
    } else if (s.callbacks.on_connect_refused) {
      s.callbacks.on_connect_refused(rc);
    }
  }
  static void on_disconnect(mosquitto*, void* obj, int rc) {
    Impl& s = self(obj);
    s.connected = false;
    if (s.callbacks.on_disconnect) s.callbacks.on_disconnect(rc);
  }
  static void on_publish(mosquitto*, void* obj, int mid) {
    Impl& s = self(obj);
    if (s.callbacks.on_publish) s.callbacks.on_publish(mid);
  }
  static void on_subscribe(mosquitto*, void* obj, int mid, int /*qos_count*/, const int* /*granted_qos*/) {
    Impl& s = self(obj);
    if (s.callbacks.on_subscribe) s.callbacks.on_subscribe(mid);
  }
  static void on_message(mosquitto*, void* obj, const mosquitto_message* m) {
    Impl& s = self(obj);
    if (!s.callbacks.on_message || m == nullptr || m->topic == nullptr) return;
    const std::string payload = m->payloadlen > 0 ? std::string(static_cast<const char*>(m->payload),
                                                                static_cast<std::size_t>(m->payloadlen))
                                                  : std::string();
    s.callbacks.on_message(m->topic, payload);
  }
};

MqttClient::MqttClient(BrokerUrl broker, MqttOptions options, Callbacks callbacks) : impl_(std::make_unique<Impl>()) {
  impl_->broker = std::move(broker);
  impl_->options = std::move(options);
  impl_->callbacks = std::move(callbacks);
}

MqttClient::~MqttClient() { stop(); }

void MqttClient::start() {
  std::lock_guard<std::mutex> lock(impl_->life);
  if (impl_->started) return;
  init_library();
  Impl& s = *impl_;
  const auto& o = s.options;
  s.mosq = mosquitto_new(o.client_id.empty() ? nullptr : o.client_id.c_str(),
                         o.client_id.empty() || o.clean_session, &s);
  if (s.mosq == nullptr) throw std::runtime_error("mqtt: mosquitto_new failed");
  mosquitto_int_option(s.mosq, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
  mosquitto_max_inflight_messages_set(s.mosq, 100);
  auto check = [&](int rc, const char* what) {
    if (rc != MOSQ_ERR_SUCCESS) {
      mosquitto_destroy(s.mosq);
      s.mosq = nullptr;
      throw std::runtime_error(std::string("mqtt: ") + what + ": " + mosquitto_strerror(rc));
    }
  };
  if (!o.username.empty())
    check(mosquitto_username_pw_set(s.mosq, o.username.c_str(), o.password.empty() ? nullptr : o.password.c_str()),
          "username/password");
  if (o.will) {
    check(mosquitto_will_set(s.mosq, o.will->topic.c_str(), static_cast<int>(o.will->payload.size()),
                             o.will->payload.data(), 1, o.will->retain),
          "last will");
  }
  if (s.broker.tls) {
    const std::string ca = o.ca_file ? o.ca_file->string() : std::string();
    check(mosquitto_tls_set(s.mosq, ca.empty() ? nullptr : ca.c_str(), ca.empty() ? "/etc/ssl/certs" : nullptr,
                            nullptr, nullptr, nullptr),
          ("TLS with CA file '" + ca + "'").c_str());
  }
  mosquitto_reconnect_delay_set(s.mosq, static_cast<unsigned>(o.reconnect_min_s),
                                static_cast<unsigned>(o.reconnect_max_s), true);
  mosquitto_connect_callback_set(s.mosq, &Impl::on_connect);
  mosquitto_disconnect_callback_set(s.mosq, &Impl::on_disconnect);
  mosquitto_publish_callback_set(s.mosq, &Impl::on_publish);
  mosquitto_subscribe_callback_set(s.mosq, &Impl::on_subscribe);
  mosquitto_message_callback_set(s.mosq, &Impl::on_message);
  // An unreachable broker is not an error here: the network thread keeps trying (reconnect back-off).
  const int rc = mosquitto_connect_async(s.mosq, s.broker.host.c_str(), s.broker.port, o.keepalive_s);
  if (rc == MOSQ_ERR_INVAL || rc == MOSQ_ERR_NOMEM) check(rc, "connect");
  check(mosquitto_loop_start(s.mosq), "network thread");
  s.started = true;
}

void MqttClient::stop() {
  std::lock_guard<std::mutex> lock(impl_->life);
  if (!impl_->started) return;
  mosquitto_disconnect(impl_->mosq);
  mosquitto_loop_stop(impl_->mosq, false);
  mosquitto_destroy(impl_->mosq);
  impl_->mosq = nullptr;
  impl_->connected = false;
  impl_->started = false;
}

bool MqttClient::connected() const { return impl_->connected; }

std::optional<int> MqttClient::publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
  if (!impl_->connected || impl_->mosq == nullptr) return std::nullopt;
  int mid = 0;
  const int rc = mosquitto_publish(impl_->mosq, &mid, topic.c_str(), static_cast<int>(payload.size()),
                                   payload.data(), qos, retain);
  if (rc != MOSQ_ERR_SUCCESS) return std::nullopt;
  return mid;
}

bool MqttClient::subscribe(const std::string& pattern, int qos) {
  if (impl_->mosq == nullptr) return false;
  return mosquitto_subscribe(impl_->mosq, nullptr, pattern.c_str(), qos) == MOSQ_ERR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------------
struct UnitPublisher::Impl {
  using Clock = std::chrono::steady_clock;
  struct Entry {
    std::string topic, payload;
    bool event = false;
    std::optional<int> mid;
    Clock::time_point sent_at{};
  };
  struct Kept {
    std::string topic, payload;
  };

  Options options;
  std::string state_topic, event_topic, status_topic, resend_topic, gone_topic;
  std::unique_ptr<MqttClient> client;
  mutable std::mutex mu;
  std::condition_variable acked;
  std::map<std::uint64_t, Entry> pending;        // seq -> message, not yet acknowledged
  std::unordered_map<int, std::uint64_t> by_mid; // libmosquitto message id -> seq
  std::map<std::uint64_t, Kept> history;         // seq -> acknowledged message (history_capacity)
  std::uint64_t next_seq = 1;
  std::optional<std::int64_t> last_state_t_ns;
  std::optional<bool> last_still;
  Counters counters;
  bool ever_connected = false;
  Clock::time_point last_resend_scan{};

  std::int64_t wall() const { return options.wall_clock_ns ? options.wall_clock_ns() : system_wall_ns(); }

  // The status message with the highest seq produced so far (lock held).
  std::string status_payload(bool online, const char* reason) const {
    telemetry::StatusMessage m{options.unit, online, wall(), reason, next_seq - 1};
    return telemetry::encode(m);
  }

  // Sends one entry (lock held). A failed send leaves it without mid: sent at the next connect.
  void send(std::uint64_t seq, Entry& e) {
    if (e.mid) by_mid.erase(*e.mid);
    e.mid = client->publish(e.topic, e.payload, 1, false);
    e.sent_at = Clock::now();
    if (e.mid) by_mid[*e.mid] = seq;
  }

  void connected_cb() {
    std::lock_guard<std::mutex> lock(mu);
    if (ever_connected) ++counters.reconnects;
    ever_connected = true;
    client->subscribe(resend_topic, 1);  // a clean session: renewed at every connect
    client->publish(status_topic, status_payload(true, "connect"), 1, true);
    // Backfill: every unacknowledged message, in seq order, at once. Also those the library already
    // held (with a mid): a clean-session reconnect need not retransmit them, and waiting for the
    // resend timeout would leave the command post blind for resend_after_s. The server drops the
    // duplicates (unit, seq).
    for (auto& [seq, e] : pending) {
      send(seq, e);
      ++counters.resent;
    }
  }

  void published_cb(int mid) {
    std::lock_guard<std::mutex> lock(mu);
    const auto it = by_mid.find(mid);
    if (it == by_mid.end()) return;  // the status message, a resend answer, or a superseded resend
    const auto p = pending.find(it->second);
    if (p != pending.end()) {
      if (options.history_capacity > 0) {
        history[p->first] = Kept{std::move(p->second.topic), std::move(p->second.payload)};
        while (history.size() > options.history_capacity) history.erase(history.begin());
      }
      pending.erase(p);
    }
    by_mid.erase(it);
    ++counters.acknowledged;
    acked.notify_all();
  }

  static void add_seq(std::vector<telemetry::SeqRange>& out, std::uint64_t seq) {
    if (!out.empty() && out.back().to + 1 == seq) out.back().to = seq;
    else out.push_back({seq, seq});
  }

  // What a resend request asks for that is in memory (lock held): re-published at once. The rest is
  // returned for the archive. Seqs not produced yet are ignored (the server never asks for them).
  std::vector<telemetry::SeqRange> answer_from_memory(const std::vector<telemetry::SeqRange>& ranges) {
    std::vector<telemetry::SeqRange> rest;
    std::uint64_t budget = telemetry::kMaxResendSeqs;
    for (const auto& r : ranges) {
      for (std::uint64_t seq = r.from; seq <= r.to && seq < next_seq && budget > 0; ++seq, --budget) {
        if (const auto p = pending.find(seq); p != pending.end()) {
          send(seq, p->second);
          ++counters.answered;
        } else if (const auto h = history.find(seq); h != history.end()) {
          if (client->publish(h->second.topic, h->second.payload, 1, false)) ++counters.answered;
        } else {
          add_seq(rest, seq);
        }
      }
    }
    return rest;
  }

  // The archive's answer for one range (no lock held): re-published; what it lacks is gone.
  void answer_from_archive(const telemetry::SeqRange& r, std::vector<telemetry::SeqRange>& gone) {
    if (!options.archive) {
      for (std::uint64_t seq = r.from; seq <= r.to; ++seq) add_seq(gone, seq);
      return;
    }
    std::optional<std::vector<ProducedMessage>> got;
    try {
      got = options.archive(r.from, r.to);
    } catch (const std::exception&) {
      got.reset();
    }
    if (!got) return;  // not readable now: not reported gone, the server asks again
    std::map<std::uint64_t, const ProducedMessage*> found;
    for (const auto& m : *got)
      if (m.seq >= r.from && m.seq <= r.to && (m.channel == telemetry::Channel::state || m.channel == telemetry::Channel::event))
        found.emplace(m.seq, &m);
    std::uint64_t sent = 0;
    for (std::uint64_t seq = r.from; seq <= r.to; ++seq) {
      const auto it = found.find(seq);
      if (it == found.end()) {
        add_seq(gone, seq);
        continue;
      }
      const auto& m = *it->second;
      if (client->publish(m.channel == telemetry::Channel::event ? event_topic : state_topic, m.payload, 1, false)) ++sent;
    }
    std::lock_guard<std::mutex> lock(mu);
    counters.answered += sent;
  }

  // A resend request from the server (network thread).
  void resend_cb(const std::string& topic, const std::string& payload) {
    if (topic != resend_topic) return;
    const auto req = telemetry::decode_resend(payload, options.unit);
    if (!req) return;
    std::vector<telemetry::SeqRange> rest;
    {
      std::lock_guard<std::mutex> lock(mu);
      ++counters.resend_requests;
      rest = answer_from_memory(req.value->ranges);
    }
    std::vector<telemetry::SeqRange> gone;
    for (const auto& r : rest) answer_from_archive(r, gone);
    std::uint64_t n_gone = 0;
    for (std::size_t i = 0; i < gone.size(); i += telemetry::kMaxResendRanges) {
      telemetry::GoneMessage g{options.unit, {}, wall()};
      for (std::size_t k = i; k < std::min(gone.size(), i + telemetry::kMaxResendRanges); ++k) {
        g.ranges.push_back(gone[k]);
        n_gone += gone[k].size();
      }
      client->publish(gone_topic, telemetry::encode(g), 1, false);
    }
    std::lock_guard<std::mutex> lock(mu);
    counters.gone += n_gone;
  }

  // Messages sent long ago and not acknowledged while connected are sent again (lock held).
  void resend_stale() {
    const auto now = Clock::now();
    if (now - last_resend_scan < std::chrono::seconds(1) || !client->connected()) return;
    last_resend_scan = now;
    const auto limit = std::chrono::duration<double>(options.resend_after_s);
    for (auto& [seq, e] : pending) {
      if (e.mid && now - e.sent_at > limit) {
        send(seq, e);
        ++counters.resent;
      }
    }
  }

  std::uint64_t enqueue(std::string payload_topic, std::string payload, bool event) {
    if (pending.size() >= options.backfill_capacity) {
      auto victim = pending.begin();
      while (victim != pending.end() && victim->second.event) ++victim;
      if (victim == pending.end()) victim = pending.begin();
      if (victim->second.mid) by_mid.erase(*victim->second.mid);
      pending.erase(victim);
      ++counters.dropped;
    }
    const std::uint64_t seq = next_seq++;
    ++counters.produced;
    Entry& e = pending[seq];
    e.topic = std::move(payload_topic);
    e.payload = std::move(payload);
    e.event = event;
    if (client->connected()) send(seq, e);
    resend_stale();
    return seq;
  }

  // A message given its seq (lock held); the copy for on_produced when one is set.
  ProducedMessage produce(telemetry::Channel channel, std::int64_t t_ns, std::string payload) {
    ProducedMessage out{0, channel, t_ns, options.on_produced ? payload : std::string()};
    const bool event = channel == telemetry::Channel::event;
    out.seq = enqueue(event ? event_topic : state_topic, std::move(payload), event);
    return out;
  }

  void produced(const ProducedMessage& m) const {
    if (options.on_produced && m.seq > 0) options.on_produced(m);
  }
};

UnitPublisher::UnitPublisher(BrokerUrl broker, MqttOptions mqtt, Options options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (!telemetry::valid_name(options.incident))
    throw InputError("<publish>", 0, "incident", "'" + options.incident + "' is not a valid incident name");
  if (!telemetry::valid_name(options.unit))
    throw InputError("<publish>", 0, "unit", "'" + options.unit + "' is not a valid unit name");
  if (options.backfill_capacity == 0) options.backfill_capacity = 1;
  s.options = std::move(options);
  s.state_topic = telemetry::topic(s.options.incident, s.options.unit, telemetry::Channel::state);
  s.event_topic = telemetry::topic(s.options.incident, s.options.unit, telemetry::Channel::event);
  s.status_topic = telemetry::topic(s.options.incident, s.options.unit, telemetry::Channel::status);
  s.resend_topic = telemetry::topic(s.options.incident, s.options.unit, telemetry::Channel::resend);
  s.gone_topic = telemetry::topic(s.options.incident, s.options.unit, telemetry::Channel::gone);
  mqtt.will = MqttWill{s.status_topic, telemetry::encode(telemetry::StatusMessage{s.options.unit, false, 0, "will", {}}), true};
  if (mqtt.client_id.empty()) mqtt.client_id = "memsnav-" + s.options.incident + "-" + s.options.unit;
  if (mqtt.username.empty()) mqtt.username = s.options.unit;
  MqttClient::Callbacks cb;
  cb.on_connect = [&s] { s.connected_cb(); };
  cb.on_publish = [&s](int mid) { s.published_cb(mid); };
  cb.on_message = [&s](const std::string& topic, const std::string& payload) { s.resend_cb(topic, payload); };
  cb.on_disconnect = [&s](int) {
    std::lock_guard<std::mutex> lock(s.mu);
    s.acked.notify_all();
  };
  s.client = std::make_unique<MqttClient>(std::move(broker), std::move(mqtt), std::move(cb));
  s.client->start();
}

UnitPublisher::~UnitPublisher() { impl_->client->stop(); }

std::uint64_t UnitPublisher::on_state(const UnitTelemetryState& st) {
  Impl& s = *impl_;
  ProducedMessage out;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    const bool still_changed = !s.last_still || *s.last_still != st.still;
    if (s.last_state_t_ns && !still_changed && s.options.rate_hz > 0 &&
        static_cast<double>(st.t_ns - *s.last_state_t_ns) < 1e9 / s.options.rate_hz * 0.999) {
      ++s.counters.skipped;
      return 0;
    }
    telemetry::StateMessage m;
    m.unit = s.options.unit;
    m.seq = s.next_seq;
    m.t_ns = st.t_ns;
    m.wall_ns = s.wall();
    for (int i = 0; i < 3; ++i) {
      m.p_nb_n[i] = st.p_nb_n[i];
      m.v_nb_n[i] = st.v_nb_n[i];
      m.cov_xy_m2[i] = st.cov_xy_m2[i];
    }
    m.heading_deg = st.heading_deg;
    m.still = st.still;
    m.battery_frac = st.battery_frac;
    m.link_dbm = st.link_dbm;
    m.navigator = s.options.navigator;
    std::string payload;
    try {
      payload = telemetry::encode(m);
    } catch (const std::invalid_argument&) {  // a diverged (NaN) state is not put on the wire
      ++s.counters.skipped;
      return 0;
    }
    s.last_state_t_ns = st.t_ns;
    s.last_still = st.still;
    out = s.produce(telemetry::Channel::state, st.t_ns, std::move(payload));
  }
  s.produced(out);
  return out.seq;
}

std::uint64_t UnitPublisher::on_event(std::int64_t t_ns, const std::string& kind, const nlohmann::json& detail) {
  Impl& s = *impl_;
  ProducedMessage out;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    telemetry::EventMessage m{s.options.unit, s.next_seq, t_ns, s.wall(), kind, detail};
    std::string payload = telemetry::encode(m);  // std::invalid_argument for an unknown kind: a caller bug
    out = s.produce(telemetry::Channel::event, t_ns, std::move(payload));
  }
  s.produced(out);
  return out.seq;
}

bool UnitPublisher::flush(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock<std::mutex> lock(s.mu);
  while (!s.pending.empty()) {
    s.resend_stale();
    if (s.acked.wait_until(lock, std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(200))) ==
            std::cv_status::timeout &&
        std::chrono::steady_clock::now() >= deadline)
      break;
  }
  return s.pending.empty();
}

void UnitPublisher::stop(std::chrono::milliseconds linger) {
  Impl& s = *impl_;
  flush(linger);
  {
    std::lock_guard<std::mutex> lock(s.mu);
    s.client->publish(s.status_topic, s.status_payload(false, "stop"), 1, true);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the status leave before DISCONNECT
  s.client->stop();
}

UnitPublisher::Counters UnitPublisher::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Counters c = impl_->counters;
  c.pending = impl_->pending.size();
  c.history = impl_->history.size();
  return c;
}

bool UnitPublisher::connected() const { return impl_->client->connected(); }

std::uint64_t UnitPublisher::next_seq() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->next_seq;
}

}  // namespace memsnav::io
