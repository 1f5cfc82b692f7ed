// `memsnav serve`: ingest loop (include/memsnav/app/serve.hpp). MQTT messages are queued by the client's
// network thread and handled here in batches of commit_interval_s: decode, store (one transaction per
// batch), alarms, live frames for the page.
#include "memsnav/app/serve.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/mqtt.hpp"
#include "serve_core.hpp"

namespace memsnav::app {
namespace tel = io::telemetry;
using detail::ServeCore;

namespace detail {

void EventHub::push(const std::string& event, const std::string& data_json) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    const std::uint64_t id = next_++;
    ring_.emplace_back(id, "id: " + std::to_string(id) + "\nevent: " + event + "\ndata: " + data_json + "\n\n");
    while (ring_.size() > 4096) ring_.pop_front();
  }
  cv_.notify_all();
}

std::vector<std::string> EventHub::wait(std::uint64_t& after, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return closed_ || next_ - 1 > after; });
  std::vector<std::string> out;
  for (const auto& [id, frame] : ring_) {
    if (id > after) {
      out.push_back(frame);
      after = id;
    }
  }
  if (after < next_ - 1) after = next_ - 1;
  return out;
}

std::uint64_t EventHub::newest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return next_ - 1;
}

void EventHub::close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool EventHub::closed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return closed_;
}

std::string Sessions::create(const std::string& user) {
  std::string token = io::random_hex(32);
  std::lock_guard<std::mutex> lock(mu_);
  tokens_[token] = {user, steady_ns_() + lifetime_ns_};
  return token;
}

bool Sessions::valid(const std::string& token) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = tokens_.find(token);
  if (it == tokens_.end()) return false;
  if (steady_ns_() > it->second.second) {
    tokens_.erase(it);
    return false;
  }
  return true;
}

std::function<std::int64_t()> ServeCore::steady_clock(const ServeRequest& r) {
  if (r.steady_clock_ns) return r.steady_clock_ns;
  return [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

void Sessions::remove(const std::string& token) {
  std::lock_guard<std::mutex> lock(mu_);
  tokens_.erase(token);
}

}  // namespace detail

namespace {

// recv_wall_ns stamps what is stored and shown (ns since 1970); recv_steady_ns times the unit's silence
// (steady clock, ns; not journalled: another process's steady clock means nothing here).
struct RawMessage {
  std::string topic, payload;
  std::int64_t recv_wall_ns = 0;
  std::int64_t recv_steady_ns = 0;
};

// Every message as received, appended (one write(2) each) before the ingest loop stores it. libmosquitto
// has already acknowledged it to the broker by then, so after a SIGKILL these files are the only copy of
// what the last transaction had not committed; a write that returned survives the process (not a power
// loss: no fsync). Two files alternate: one is filled while the batch of the other is committed, and a
// file is emptied once its batch is. Replayed at start in arrival order; the store drops the (unit, seq)
// already committed.
class Journal {
 public:
  explicit Journal(const std::filesystem::path& db) : paths_{db.string() + ".inbox-a", db.string() + ".inbox-b"} {}
  ~Journal() {
    for (const int fd : fds_)
      if (fd >= 0) ::close(fd);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// What both files hold (complete records, in arrival order); a torn last record is ignored.
  std::vector<RawMessage> recover() const {
    std::vector<std::pair<std::uint64_t, RawMessage>> all;
    for (const auto& p : paths_) {
      std::ifstream in(p, std::ios::binary);
      std::ostringstream buf;
      buf << in.rdbuf();
      const std::string data = buf.str();
      std::size_t at = 0;
      while (data.size() - at >= kHeader) {
        Header h{};
        std::memcpy(&h, data.data() + at, kHeader);
        if (h.topic_len > kMaxField || h.payload_len > kMaxField || data.size() - at - kHeader < h.topic_len + h.payload_len)
          break;
        RawMessage m{data.substr(at + kHeader, h.topic_len), data.substr(at + kHeader + h.topic_len, h.payload_len),
                     h.recv_wall_ns};
        all.emplace_back(h.index, std::move(m));
        at += kHeader + h.topic_len + h.payload_len;
      }
    }
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<RawMessage> out;
    for (auto& [i, m] : all) out.push_back(std::move(m));
    return out;
  }
  /// Opens both files empty (after recover() and the commit of what it returned).
  void open() {
    for (std::size_t i = 0; i < 2; ++i) {
      fds_[i] = ::open(paths_[i].c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0600);
      if (fds_[i] < 0) throw std::runtime_error("cannot open the incident journal " + paths_[i]);
    }
  }
  void append(const RawMessage& m) {
    if (m.topic.size() > kMaxField || m.payload.size() > kMaxField) return;  // refused as oversized anyway
    const Header h{next_++, m.recv_wall_ns, static_cast<std::uint32_t>(m.topic.size()),
                   static_cast<std::uint32_t>(m.payload.size())};
    std::string rec(reinterpret_cast<const char*>(&h), kHeader);
    rec += m.topic;
    rec += m.payload;
    // A failed write loses only the crash protection of this message, never the message itself.
    (void)!::write(fds_[active_], rec.data(), rec.size());
  }
  /// Switches the file appended to; returns the one holding the batch just taken.
  std::size_t rotate() {
    const std::size_t full = active_;
    active_ = 1 - active_;
    return full;
  }
  /// Empties a file whose batch is committed.
  void clear(std::size_t i) { (void)!::ftruncate(fds_[i], 0); }

 private:
  struct Header {
    std::uint64_t index;
    std::int64_t recv_wall_ns;
    std::uint32_t topic_len, payload_len;
  };
  static constexpr std::size_t kHeader = sizeof(Header);
  static constexpr std::uint32_t kMaxField = 1u << 20;
  std::array<std::string, 2> paths_;
  std::array<int, 2> fds_{-1, -1};
  std::size_t active_ = 0;
  std::uint64_t next_ = 0;
};

class Ingest {
 public:
  Ingest(ServeCore& core, std::function<std::int64_t()> wall, std::function<std::int64_t()> steady)
      : core_(core), wall_(std::move(wall)), steady_(std::move(steady)), monitor_(core.request.limits),
        journal_(core.request.db) {
    for (const auto& a : core_.store.alarms(true)) alarm_ids_[{a.unit, a.kind}] = a.id;
    const std::int64_t now_wall_ns = wall_(), now_steady_ns = steady_();
    for (const auto& u : core_.store.units()) {
      std::vector<tel::SeqRange> given_up;
      for (const auto& g : core_.store.gaps(u.name)) given_up.push_back(g.range);
      planner_.seed(u.name, core_.store.seq_ranges(u.name), given_up);
      planner_.status(u.name, u.online, std::nullopt);
      std::set<std::string> active;
      for (const auto& [key, id] : alarm_ids_)
        if (key.first == u.name) active.insert(key.second);
      monitor_.seed(u.name, steady_of_wall_stamp(u.last_recv_ns, now_wall_ns, now_steady_ns), u.online, active);
    }
  }

  /// Stores what the journal holds from a server killed before committing it (before the broker client
  /// starts), then starts journalling afresh.
  void recover() {
    queue_ = journal_.recover();
    const std::int64_t now_wall_ns = wall_(), now_steady_ns = steady_();
    for (auto& m : queue_) m.recv_steady_ns = steady_of_wall_stamp(m.recv_wall_ns, now_wall_ns, now_steady_ns);
    run_batch(false);
    journal_.open();
    journaling_ = true;
  }

  /// How resend requests go out (the broker client; set before it starts). Until then none are made.
  void set_publisher(std::function<bool(const std::string& topic, const std::string& payload)> publish) {
    publish_ = std::move(publish);
  }

  void enqueue(const std::string& topic, const std::string& payload) {
    std::lock_guard<std::mutex> lock(mu_);
    if (queue_.size() >= kMaxQueued) {
      ++core_.overflow;
      return;
    }
    queue_.push_back({topic, payload, wall_(), steady_()});
    if (journaling_) journal_.append(queue_.back());
  }

  // One batch: everything queued, in one transaction, then the silence check; then its journal file is
  // emptied.
  void run_batch(bool journaled = true) {
    std::vector<RawMessage> batch;
    std::size_t file = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      batch.swap(queue_);
      if (journaled) file = journal_.rotate();
    }
    core_.store.begin();
    for (const auto& m : batch) handle(m);
    apply(monitor_.tick(steady_()));
    request_resends();
    core_.store.commit();
    if (journaled) journal_.clear(file);
  }

 private:
  static constexpr std::size_t kMaxQueued = 200'000;

  void refuse(tel::Reject reason, const std::string& unit) {
    core_.store.count_rejection(reason, unit);
    std::lock_guard<std::mutex> lock(core_.counters_mu);
    auto& c = core_.counters;
    if (reason == tel::Reject::duplicate) ++c.duplicates;
    else ++c.rejected;
    ++c.reasons[std::string(tel::reject_name(reason))];
  }

  // Asks units for the seqs missing from the store (serve_resend.hpp), rate-limited by the planner;
  // records what it gives up. Only while the broker is connected: a request made offline would be lost
  // and still count as an attempt.
  void request_resends() {
    if (publish_ && core_.broker_connected) {
      std::vector<detail::ResendPlanner::Request> given_up;
      const auto requests = planner_.due(steady_(), given_up);
      for (const auto& g : given_up)
        for (const auto& r : g.ranges) give_up(g.unit, r, "no_answer");
      for (const auto& q : requests) {
        if (!publish_(tel::topic(core_.request.incident, q.unit, tel::Channel::resend),
                      tel::encode(tel::ResendRequest{q.unit, q.ranges, wall_()})))
          continue;
        std::lock_guard<std::mutex> lock(core_.counters_mu);
        ++core_.counters.resend_requests;
      }
    }
    auto view = planner_.view();
    std::lock_guard<std::mutex> lock(core_.resend_mu);
    core_.resend.swap(view);
  }

  void give_up(const std::string& unit, const tel::SeqRange& r, const char* reason) {
    core_.store.record_gap({unit, r, reason, wall_()});
    nlohmann::json j = {{"unit", unit}, {"from", r.from}, {"to", r.to}, {"reason", reason}};
    core_.hub.push("gap", j.dump());
    std::lock_guard<std::mutex> lock(core_.counters_mu);
    core_.counters.gap_seqs += r.size();
  }

  void accepted() {
    std::lock_guard<std::mutex> lock(core_.counters_mu);
    ++core_.counters.accepted;
  }

  void handle(const RawMessage& raw) {
    const auto in = tel::decode(raw.topic, raw.payload, core_.request.incident);
    if (in.reason != tel::Reject::none) {
      refuse(in.reason, in.unit_hint);
      return;
    }
    if (in.state) {
      const bool backfilled = raw.recv_wall_ns - in.state->wall_ns > 2'000'000'000;
      planner_.stored(in.state->unit, in.state->seq);
      if (core_.store.add_state(*in.state, raw.recv_wall_ns, backfilled)) {
        accepted();
        core_.hub.push("state", detail::state_json({*in.state, raw.recv_wall_ns, backfilled}));
      } else {
        refuse(tel::Reject::duplicate, in.unit_hint);
      }
      apply(monitor_.on_state(*in.state, raw.recv_steady_ns));
    } else if (in.event) {
      planner_.stored(in.event->unit, in.event->seq);
      if (core_.store.add_event(*in.event, raw.recv_wall_ns)) {
        accepted();
        nlohmann::json j = {{"unit", in.event->unit}, {"seq", in.event->seq}, {"t_ns", in.event->t_ns},
                            {"recv_ns", raw.recv_wall_ns}, {"kind", in.event->kind}, {"detail", in.event->detail}};
        core_.hub.push("event", j.dump());
      } else {
        refuse(tel::Reject::duplicate, in.unit_hint);
      }
      apply(monitor_.on_event(*in.event, raw.recv_steady_ns));
    } else if (in.status) {
      core_.store.set_status(*in.status, raw.recv_wall_ns);
      accepted();
      nlohmann::json j = {{"unit", in.status->unit}, {"online", in.status->online}, {"reason", in.status->reason},
                          {"recv_ns", raw.recv_wall_ns}};
      core_.hub.push("status", j.dump());
      apply(monitor_.on_status(*in.status, raw.recv_steady_ns));
      planner_.status(in.status->unit, in.status->online, in.status->last_seq);
    } else if (in.gone) {
      for (const auto& r : planner_.gone(in.gone->unit, in.gone->ranges)) give_up(in.gone->unit, r, "gone");
    }
    // in.resend: the server's own request, back through its subscription; nothing to do.
  }

  void apply(const std::vector<AlarmChange>& changes) {
    const std::int64_t now = wall_();
    for (const auto& c : changes) {
      const std::pair<std::string, std::string> key{c.unit, c.kind};
      if (c.active) {
        alarm_ids_[key] = core_.store.raise_alarm(c.unit, c.kind, now, c.detail);
        std::lock_guard<std::mutex> lock(core_.counters_mu);
        ++core_.counters.alarms_raised;
      } else if (const auto it = alarm_ids_.find(key); it != alarm_ids_.end()) {
        core_.store.clear_alarm(it->second, now);
        alarm_ids_.erase(it);
      }
      nlohmann::json j = {{"unit", c.unit}, {"kind", c.kind}, {"active", c.active}, {"detail", c.detail},
                          {"at_ns", now}};
      core_.hub.push("alarm", j.dump());
    }
  }

  ServeCore& core_;
  std::function<std::int64_t()> wall_;    // wall, ns since 1970: every stamp stored, journalled or shown
  std::function<std::int64_t()> steady_;  // steady, ns: the alarm monitor's silence and the resend planner
  AlarmMonitor monitor_;
  std::map<std::pair<std::string, std::string>, std::int64_t> alarm_ids_;
  std::mutex mu_;
  std::vector<RawMessage> queue_;
  Journal journal_;
  bool journaling_ = false;
  detail::ResendPlanner planner_;
  std::function<bool(const std::string&, const std::string&)> publish_;
};

void check_request(const ServeRequest& r) {
  if (!tel::valid_name(r.incident)) throw RequestError("incident", "'" + r.incident + "' is not a valid incident name");
  if (r.db.empty()) throw RequestError("db", "no incident store given");
  if (r.http_port < 0 || r.http_port > 65535) throw RequestError("http_port", "not 0..65535");
  if (r.tls_cert.has_value() != r.tls_key.has_value())
    throw RequestError(r.tls_cert ? "tls_key" : "tls_cert", "give both the TLS certificate and its key");
  if (r.users.empty()) throw RequestError("users", "a users file is required (no positions without a login)");
  if (!(r.commit_interval_s > 0 && r.commit_interval_s <= 5)) throw RequestError("commit_interval_s", "not in (0, 5] s");
  if (!(r.session_hours > 0 && r.session_hours <= 8760)) throw RequestError("session_hours", "not in (0, 8760] h");
  if (!(r.limits.motionless_s > 0) || !(r.limits.silence_s > 0) || !(r.limits.sigma_limit_m > 0))
    throw RequestError("limits", "alarm limits must be positive");
}

std::int64_t system_wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

ServeResult serve(const ServeRequest& request) {
  check_request(request);
  io::BrokerUrl url;
  try {
    url = io::parse_broker_url(request.broker);
  } catch (const InputError& e) {
    throw RequestError("broker", e.message());
  }
  ServeCore core(request, io::UsersFile::load(request.users));
  auto wall = request.wall_clock_ns ? request.wall_clock_ns : std::function<std::int64_t()>(system_wall_ns);
  Ingest ingest(core, wall, ServeCore::steady_clock(request));
  ingest.recover();

  io::MqttOptions mqtt;
  mqtt.client_id = "memsnav-serve-" + request.incident;
  mqtt.clean_session = false;  // the broker queues for the server while it is away
  mqtt.username = request.mqtt_username;
  mqtt.password = request.mqtt_password;
  mqtt.ca_file = request.mqtt_ca_file;
  io::MqttClient* client_ptr = nullptr;
  io::MqttClient::Callbacks cb;
  const std::string filter = tel::incident_filter(request.incident);
  cb.on_connect = [&] {
    core.broker_connected = true;
    client_ptr->subscribe(filter, 1);
  };
  cb.on_subscribe = [&](int) {
    core.broker_subscribed = true;
    if (request.on_subscribed) request.on_subscribed();
  };
  cb.on_disconnect = [&](int) { core.broker_connected = core.broker_subscribed = false; };
  cb.on_connect_refused = [&](int rc) { core.broker_refused = rc; };
  cb.on_message = [&](const std::string& t, const std::string& p) { ingest.enqueue(t, p); };
  io::MqttClient client(url, mqtt, cb);
  client_ptr = &client;
  ingest.set_publisher([&client](const std::string& topic, const std::string& payload) {
    return client.publish(topic, payload, 1, false).has_value();
  });

  detail::HttpFrontEnd http(core);
  const int port = http.start();
  client.start();
  if (request.on_ready) request.on_ready(port);

  const auto period = std::chrono::duration<double>(request.commit_interval_s);
  while (!(request.should_stop && request.should_stop())) {
    std::this_thread::sleep_for(period);
    ingest.run_batch();
  }
  client.stop();
  ingest.run_batch();  // what arrived before the disconnect
  core.hub.close();
  http.stop();
  std::lock_guard<std::mutex> lock(core.counters_mu);
  return core.counters;
}

}  // namespace memsnav::app
