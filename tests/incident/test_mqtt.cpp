// MQTT client and UnitPublisher against a real mosquitto (tests/support/mosquitto_broker.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "forked_child.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/mqtt.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
namespace tel = memsnav::io::telemetry;
using memsnav::test::wait_for;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

// The command post's side: a persistent-session subscriber that collects what arrives.
struct Collector {
  std::mutex mu;
  std::vector<std::pair<std::string, std::string>> messages;
  std::atomic<bool> subscribed{false};
  std::unique_ptr<io::MqttClient> client;

  Collector(const io::BrokerUrl& url, const std::string& id) {
    io::MqttOptions o;
    o.client_id = id;
    o.clean_session = false;
    o.username = "command-post";
    o.password = "cp-secret";
    io::MqttClient::Callbacks cb;
    cb.on_connect = [this] { subscribed = client->subscribe("memsnav/v1/fire7/+/+", 1); };
    cb.on_message = [this](const std::string& t, const std::string& p) {
      std::lock_guard<std::mutex> lock(mu);
      messages.emplace_back(t, p);
    };
    client = std::make_unique<io::MqttClient>(url, o, cb);
    client->start();
  }
  std::set<std::uint64_t> seqs(const std::string& unit) {
    std::lock_guard<std::mutex> lock(mu);
    std::set<std::uint64_t> out;
    for (const auto& [t, p] : messages) {
      const auto in = tel::decode(t, p, "fire7");
      if (in.state && in.state->unit == unit) out.insert(in.state->seq);
      if (in.event && in.event->unit == unit) out.insert(in.event->seq);
    }
    return out;
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mu);
    return messages.size();
  }
};

io::UnitTelemetryState state_at(double t_s) {
  io::UnitTelemetryState s;
  s.t_ns = static_cast<std::int64_t>(t_s * 1e9);
  s.p_nb_n[0] = t_s;
  s.cov_xy_m2[0] = s.cov_xy_m2[2] = 0.01 * t_s;
  return s;
}

io::MqttOptions unit_login(const std::string& unit) {
  io::MqttOptions o;
  o.username = unit;
  o.password = kIncidentLogins.at(unit);
  return o;
}

}  // namespace

TEST(BrokerUrl, Parses) {
  const auto b = io::parse_broker_url("mqtt://127.0.0.1:1999");
  EXPECT_EQ(b.host, "127.0.0.1");
  EXPECT_EQ(b.port, 1999);
  EXPECT_FALSE(b.tls);
  EXPECT_EQ(io::parse_broker_url("mqtts://cp.local").port, 8883);
  EXPECT_TRUE(io::parse_broker_url("mqtts://cp.local").tls);
  EXPECT_THROW(io::parse_broker_url("http://x:1"), memsnav::InputError);
  EXPECT_THROW(io::parse_broker_url("mqtt://x:99999"), memsnav::InputError);
  EXPECT_THROW(io::parse_broker_url("mqtt://:1883"), memsnav::InputError);
}

TEST(UnitPublisher, PublishesRateLimitedStatesAndEventsAcknowledged) {
  memsnav::test::ScratchDir dir("mqtt-pub");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  const auto url = io::parse_broker_url(broker.url());
  Collector cp(url, "cp-test-1");
  ASSERT_TRUE(wait_for([&] { return cp.subscribed.load(); }, 5s)) << broker.log();
  io::UnitPublisher pub(url, unit_login("E1"), {"fire7", "E1", "planar", 10.0, 1000, 10.0, {}, 0, {}, {}});
  ASSERT_TRUE(wait_for([&] { return pub.connected(); }, 5s));
  EXPECT_EQ(pub.on_event(0, "start"), 1u);
  for (int i = 0; i < 200; ++i) pub.on_state(state_at(i * 0.01));  // 2 s of data at 100 Hz -> 20 at 10 Hz
  EXPECT_TRUE(pub.flush(5s));
  const auto c = pub.counters();
  EXPECT_EQ(c.produced, 21u);
  EXPECT_EQ(c.skipped, 180u);
  EXPECT_EQ(c.acknowledged, 21u);
  EXPECT_EQ(c.pending, 0u);
  ASSERT_TRUE(wait_for([&] { return cp.seqs("E1").size() == 21; }, 5s));
  EXPECT_EQ(*cp.seqs("E1").begin(), 1u);
  EXPECT_EQ(*cp.seqs("E1").rbegin(), 21u);
}

TEST(UnitPublisher, AclRefusesAnotherUnitsName) {
  memsnav::test::ScratchDir dir("mqtt-acl");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  const auto url = io::parse_broker_url(broker.url());
  Collector cp(url, "cp-test-2");
  ASSERT_TRUE(wait_for([&] { return cp.subscribed.load(); }, 5s));
  // E2 logs in as itself but publishes as E1 (topic and payload): the broker's ACL drops it.
  io::MqttClient rogue(url, unit_login("E2"), {});
  rogue.start();
  ASSERT_TRUE(wait_for([&] { return rogue.connected(); }, 5s));
  tel::StateMessage m;
  m.unit = "E1";
  m.seq = 1;
  ASSERT_TRUE(rogue.publish(tel::topic("fire7", "E1", tel::Channel::state), tel::encode(m), 1, false));
  m.unit = "E2";
  ASSERT_TRUE(rogue.publish(tel::topic("fire7", "E2", tel::Channel::state), tel::encode(m), 1, false));
  ASSERT_TRUE(wait_for([&] { return cp.seqs("E2").size() == 1; }, 5s));  // its own name goes through
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(cp.seqs("E1").empty());
  // A wrong password is refused at connect.
  io::MqttOptions bad = unit_login("E1");
  bad.password = "guess";
  std::atomic<int> refused{-1};
  io::MqttClient::Callbacks cb;
  cb.on_connect_refused = [&](int rc) { refused = rc; };
  io::MqttClient intruder(url, bad, cb);
  intruder.start();
  ASSERT_TRUE(wait_for([&] { return refused.load() >= 0; }, 5s));
  EXPECT_FALSE(intruder.connected());
}

TEST(UnitPublisher, LastWillAnnouncesADeadUnit) {
  memsnav::test::ScratchDir dir("mqtt-will");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  const auto url = io::parse_broker_url(broker.url());
  // A unit process that dies without disconnecting, forked before the collector's network thread exists.
  memsnav::test::ForkedChild unit([&] {
    io::UnitPublisher pub(url, unit_login("E2"), {"fire7", "E2", "", 0.0, 100, 10.0, {}, 0, {}, {}});
    for (int i = 0; i < 1000; ++i) std::this_thread::sleep_for(10ms);
  });
  Collector cp(url, "cp-test-3");
  ASSERT_TRUE(wait_for([&] { return cp.subscribed.load(); }, 5s));
  unit.go();
  auto status_of = [&](bool online) {
    std::lock_guard<std::mutex> lock(cp.mu);
    for (const auto& [t, p] : cp.messages) {
      const auto in = tel::decode(t, p, "fire7");
      if (in.status && in.status->unit == "E2" && in.status->online == online) return true;
    }
    return false;
  };
  ASSERT_TRUE(wait_for([&] { return status_of(true); }, 10s));
  unit.kill();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_for([&] { return status_of(false); }, 10s));  // 1.5 x keep-alive 5 s
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 9s);
}

TEST(UnitPublisher, BackfillsAfterBrokerOutageWithoutGaps) {
  memsnav::test::ScratchDir dir("mqtt-outage");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  const auto url = io::parse_broker_url(broker.url());
  Collector cp(url, "cp-test-4");
  ASSERT_TRUE(wait_for([&] { return cp.subscribed.load(); }, 5s));
  std::this_thread::sleep_for(1200ms);  // the broker autosaves the persistent session (autosave_interval 1)
  io::MqttOptions login = unit_login("E1");
  io::UnitPublisher pub(url, login, {"fire7", "E1", "", 0.0, 10000, 10.0, {}, 0, {}, {}});
  ASSERT_TRUE(wait_for([&] { return pub.connected(); }, 5s));
  int n = 0;
  for (; n < 50; ++n) pub.on_state(state_at(n * 0.1));
  ASSERT_TRUE(pub.flush(5s));
  // Acknowledged by the broker is not yet delivered: a message the broker holds for the command post in
  // memory when it is SIGKILLed is lost (mosquitto saves its state every autosave_interval, not per
  // message). The outage starts once the command post has everything sent so far.
  ASSERT_TRUE(wait_for([&] { return cp.seqs("E1").size() == 50; }, 10s)) << cp.seqs("E1").size();
  std::this_thread::sleep_for(1200ms);  // and the broker has saved the session with nothing in flight
  broker.kill();
  ASSERT_TRUE(wait_for([&] { return !pub.connected(); }, 5s));
  for (; n < 120; ++n) pub.on_state(state_at(n * 0.1));  // produced during the outage
  EXPECT_GE(pub.counters().pending, 70u);
  broker.start();
  for (; n < 150; ++n) {
    pub.on_state(state_at(n * 0.1));
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(pub.flush(10s)) << pub.counters().pending;
  // The command post reconnects with its own back-off (up to 4 s) before the broker hands it the queue.
  ASSERT_TRUE(wait_for([&] { return cp.seqs("E1").size() == 150; }, 20s)) << [&] {
    std::string missing;
    const auto got = cp.seqs("E1");
    for (std::uint64_t q = 1; q <= 150; ++q)
      if (!got.count(q)) missing += " " + std::to_string(q);
    return "missing:" + missing;
  }();
  EXPECT_EQ(*cp.seqs("E1").rbegin(), 150u);
  EXPECT_GE(pub.counters().reconnects, 1u);
  EXPECT_GE(pub.counters().resent, 1u);
}
