// `memsnav record --publish`: a simulated unit records into its run store and publishes its telemetry to
// a real mosquitto (passwords + ACL); a command-post subscriber checks that every message the recorder
// says it produced arrived once, in seq order, with the run's start and stop events and the final
// offline status.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/run_store.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
using memsnav::test::run_memsnav;
using nlohmann::json;
using memsnav::test::wait_for;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

// Everything published under the incident, as the command post sees it.
class Listener {
 public:
  explicit Listener(const std::string& url) {
    io::MqttOptions o;
    o.username = "command-post";
    o.password = kIncidentLogins.at("command-post");
    io::MqttClient::Callbacks cb;
    cb.on_connect = [this] { client_->subscribe("memsnav/v1/fire7/#", 1); };
    cb.on_message = [this](const std::string& topic, const std::string& payload) {
      std::lock_guard<std::mutex> lock(m_);
      messages_.emplace_back(topic, payload);
    };
    client_ = std::make_unique<io::MqttClient>(io::parse_broker_url(url), o, cb);
    client_->start();
  }
  std::vector<std::pair<std::string, std::string>> messages() const {
    std::lock_guard<std::mutex> lock(m_);
    return messages_;
  }
  bool connected() const { return client_->connected(); }

 private:
  mutable std::mutex m_;
  std::vector<std::pair<std::string, std::string>> messages_;
  std::unique_ptr<io::MqttClient> client_;
};

}  // namespace

TEST(RecordPublish, EveryProducedMessageArrivesOnceInOrder) {
  memsnav::test::ScratchDir dir{"record-publish"};
  memsnav::test::MosquittoBroker broker{dir.path(), kIncidentLogins};
  Listener cp(broker.url());
  ASSERT_TRUE(wait_for([&] { return cp.connected(); }, 10s)) << broker.log();
  std::this_thread::sleep_for(200ms);  // the subscription is sent from on_connect
  const auto pw = dir / "e1.pw";
  std::ofstream(pw) << "e1-pw\n";
  const auto db = dir / "run.db";

  const auto r = run_memsnav("record --source sim:stationary --fast --duration 40 --points 10 --mode standalone"
                             " --publish " + broker.url() + " --unit E1 --incident fire7 --mqtt-password-file '" +
                             pw.string() + "' --out '" + db.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out << broker.log();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(Published (\d+) telemetry messages: (\d+) acknowledged)")))
      << r.out;
  const std::uint64_t produced = std::stoull(m[1]), acked = std::stoull(m[2]);
  EXPECT_EQ(acked, produced) << r.out;
  ASSERT_GT(produced, 20U) << "40 s of data at 2 Hz gives about 80 states";

  // Every seq 1..produced exactly once on state/event, start and stop among the events, offline at the end.
  const auto states_and_events = [&] {
    std::size_t n = 0;
    for (const auto& [topic, payload] : cp.messages())
      if (topic.find("/status") == std::string::npos) ++n;
    return n;
  };
  ASSERT_TRUE(wait_for([&] { return states_and_events() >= produced; }, 10s)) << states_and_events() << " of " << produced;
  std::set<std::uint64_t> seqs;
  std::vector<std::string> kinds;
  std::uint64_t last_seq = 0;
  bool in_order = true, offline = false;
  for (const auto& [topic, payload] : cp.messages()) {
    const auto j = json::parse(payload, nullptr, false);
    ASSERT_TRUE(j.is_object()) << payload;
    EXPECT_EQ(j.value("unit", ""), "E1");
    if (topic == "memsnav/v1/fire7/E1/status") {
      offline = j.value("status", "") == "offline" && j.value("reason", "") == "stop";
      continue;
    }
    const auto seq = j.at("seq").get<std::uint64_t>();
    EXPECT_TRUE(seqs.insert(seq).second) << "seq " << seq << " arrived twice";
    in_order = in_order && seq > last_seq;
    last_seq = seq;
    if (topic == "memsnav/v1/fire7/E1/event") kinds.push_back(j.value("kind", ""));
  }
  EXPECT_TRUE(in_order);
  EXPECT_EQ(seqs.size(), produced);
  EXPECT_EQ(*seqs.begin(), 1U);
  EXPECT_EQ(*seqs.rbegin(), produced);
  ASSERT_FALSE(kinds.empty());
  EXPECT_EQ(kinds.front(), "start");
  EXPECT_EQ(kinds.back(), "stop");
  EXPECT_TRUE(offline) << "the last status is the recorder's own offline (reason stop), not the will";

  // The run store holds the recording whatever the link did.
  const auto v = run_memsnav("verify --json '" + db.string() + "'", memsnav::test::Streams::stdout_only);
  ASSERT_EQ(v.rc, 0) << v.out;
  const auto vj = json::parse(v.out);
  EXPECT_TRUE(vj["ok"].get<bool>());
  EXPECT_TRUE(vj["complete"].get<bool>());
  EXPECT_GT(vj["samples"].get<std::uint64_t>(), 200U);

  // ... and every telemetry message as it was sent, read back by seq (what a resend request is answered
  // from once the message left the unit's memory: docs/telemetry.md, "Resend").
  std::map<std::uint64_t, std::string> sent;
  for (const auto& [topic, payload] : cp.messages())
    if (topic.find("/status") == std::string::npos) sent[json::parse(payload).at("seq").get<std::uint64_t>()] = payload;
  const auto kept = io::read_run_events(db, "telemetry", 1, produced);
  ASSERT_EQ(kept.size(), produced);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto d = json::parse(kept[i].detail_json);
    EXPECT_EQ(d.at("seq").get<std::uint64_t>(), i + 1);
    EXPECT_EQ(d.at("payload").dump(), sent[i + 1]) << "seq " << i + 1;
    EXPECT_EQ(d.at("channel").get<std::string>(), sent[i + 1].find("\"kind\"") != std::string::npos ? "event" : "state");
  }
  EXPECT_EQ(io::read_run_events(db, "telemetry", produced + 1, produced + 100).size(), 0U);
}

// record and run share their publish options (apps/memsnav/publish_cli.hpp): both refuse the same bad
// ones as usage errors naming the option, before any run is created.
TEST(PublishOptions, BadOnesAreUsageErrorsOfRecordAndRun) {
  memsnav::test::ScratchDir dir{"publish-bad"};
  struct Command {
    std::string args;  // the command without its publish options
    std::string out;   // what it would create
  };
  const Command commands[] = {
      {"record --source sim:stationary --fast --duration 1", (dir / "x.db").string()},
      {"run --source sim:square --points 10 --samples 20", (dir / "run").string()},
  };
  for (const auto& c : commands) {
    SCOPED_TRACE(c.args);
    const std::string out = " --out '" + c.out + "'";
    const auto bad_url = run_memsnav(c.args + " --publish http://h:1 --unit E1 --incident fire7" + out);
    EXPECT_EQ(bad_url.rc, 64) << bad_url.out;
    EXPECT_NE(bad_url.out.find("--publish"), std::string::npos) << bad_url.out;
    const auto bad_unit = run_memsnav(c.args + " --publish mqtt://127.0.0.1:1 --unit 'E 1' --incident fire7" + out);
    EXPECT_EQ(bad_unit.rc, 64) << bad_unit.out;
    EXPECT_NE(bad_unit.out.find("--unit"), std::string::npos) << bad_unit.out;
    const auto no_publish = run_memsnav(c.args + " --unit E1" + out);
    EXPECT_NE(no_publish.rc, 0) << no_publish.out;
    EXPECT_FALSE(std::filesystem::exists(c.out)) << "a refused request creates nothing";
  }
}

namespace {

// The state messages of one `record --publish` run with `method`, as the command post received them.
std::vector<json> record_states(const std::string& method, const std::string& name) {
  memsnav::test::ScratchDir dir{name};
  memsnav::test::MosquittoBroker broker{dir.path(), kIncidentLogins};
  Listener cp(broker.url());
  EXPECT_TRUE(wait_for([&] { return cp.connected(); }, 10s)) << broker.log();
  std::this_thread::sleep_for(200ms);  // the subscription is sent from on_connect
  std::ofstream(dir / "e1.pw") << "e1-pw\n";
  // sim:square: a 20 s still pre-roll, then 0.91 m legs of 9 s with 5 s stops. 10 calibration points per
  // phase at 1 / 0.165 s: gathering starts at 3.3 s, so the navigator sees about 17 s at rest first.
  const auto r = run_memsnav("record --source sim:square --fast --points 10 --mode standalone --method " + method +
                             " --publish " + broker.url() + " --unit E1 --incident fire7 --publish-rate 2"
                             " --mqtt-password-file '" + (dir / "e1.pw").string() + "' --out '" +
                             (dir / "run.db").string() + "'");
  EXPECT_EQ(r.rc, 0) << r.out << broker.log();
  std::smatch m;
  if (!std::regex_search(r.out, m, std::regex(R"(Published (\d+) telemetry messages)"))) {
    ADD_FAILURE() << r.out;
    return {};
  }
  const std::uint64_t produced = std::stoull(m[1]);
  const auto received = [&] {
    std::size_t n = 0;
    for (const auto& [topic, payload] : cp.messages())
      if (topic.find("/status") == std::string::npos) ++n;
    return n;
  };
  EXPECT_TRUE(wait_for([&] { return received() >= produced; }, 10s)) << received() << " of " << produced;
  std::vector<json> states;
  for (const auto& [topic, payload] : cp.messages())
    if (topic == "memsnav/v1/fire7/E1/state") states.push_back(json::parse(payload));
  return states;
}

double t_s(const json& s) { return static_cast<double>(s.at("t_ns").get<std::int64_t>()) * 1e-9; }
double trace(const json& s) { return s["cov_xy_m2"][0].get<double>() + s["cov_xy_m2"][2].get<double>(); }

}  // namespace

// A filter's full state goes out: its velocity, its horizontal covariance (positive definite, growing
// while the unit moves without aiding) and its own zero-velocity decision.
TEST(RecordPublish, FilterStatePublishesVelocityCovarianceAndStill) {
  const auto states = record_states("planar-ekf", "record-publish-ekf");
  ASSERT_GT(states.size(), 60U);
  constexpr double kGathering_s = 4.0, kMoving_s = 20.0;  // see record_states
  std::size_t gathering = 0, detected_still = 0, moving = 0, growing_pairs = 0;
  double max_speed = 0.0;
  const json* prev_moving = nullptr;
  for (const auto& s : states) {
    EXPECT_EQ(s.value("navigator", ""), "planar-ekf");
    if (t_s(s) < kGathering_s) continue;
    ++gathering;
    const double xx = s["cov_xy_m2"][0], xy = s["cov_xy_m2"][1], yy = s["cov_xy_m2"][2];
    EXPECT_GT(xx, 0.0) << s.dump();
    EXPECT_GT(xx * yy - xy * xy, 0.0) << "positive definite: " << s.dump();
    EXPECT_GT(s["ellipse"]["b_m"].get<double>(), 0.0) << s.dump();
    if (s["still"].get<bool>()) {
      if (t_s(s) < kMoving_s) ++detected_still;  // the navigator's detector, not the calibration
      prev_moving = nullptr;  // a zero-velocity update may shrink the covariance
      continue;
    }
    if (t_s(s) < kMoving_s + 1.0) continue;
    ++moving;
    max_speed = std::max(max_speed, std::hypot(s["v_nb_n"][0].get<double>(), s["v_nb_n"][1].get<double>()));
    if (prev_moving && t_s(*prev_moving) < t_s(s)) {
      EXPECT_GE(trace(s), trace(*prev_moving) * (1.0 - 1e-9)) << "uncertainty grows while moving: " << s.dump();
      if (trace(s) > trace(*prev_moving)) ++growing_pairs;
    }
    prev_moving = &s;
  }
  EXPECT_GT(gathering, 50U);
  EXPECT_GT(detected_still, 0U) << "the detector finds the pre-roll at rest";
  ASSERT_GT(moving, 20U);
  EXPECT_GT(growing_pairs, moving / 2);
  EXPECT_GT(max_speed, 0.05) << "walking the square: velocity is published, m/s";
  EXPECT_GT(trace(states.back()), 10.0 * trace(*std::find_if(states.begin(), states.end(), [&](const json& s) {
    return t_s(s) >= kMoving_s + 1.0;
  })));
}

// Legacy has neither covariance nor detector: zeros say "not estimated" (no ellipse on the page), still
// only while the run flow calibrates; its velocity is published all the same.
TEST(RecordPublish, NavigatorWithoutCovariancePublishesZeros) {
  const auto states = record_states("legacy", "record-publish-legacy");
  ASSERT_GT(states.size(), 60U);
  double max_speed = 0.0;
  for (const auto& s : states) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(s["cov_xy_m2"][i].get<double>(), 0.0) << s.dump();
    EXPECT_EQ(s["ellipse"]["a_m"].get<double>(), 0.0);
    if (t_s(s) > 4.0) {
      EXPECT_FALSE(s["still"].get<bool>()) << "legacy has no detector: " << s.dump();
    }
    max_speed = std::max(max_speed, std::hypot(s["v_nb_n"][0].get<double>(), s["v_nb_n"][1].get<double>()));
  }
  EXPECT_TRUE(std::any_of(states.begin(), states.end(), [](const json& s) { return t_s(s) < 3.0 && s["still"].get<bool>(); }))
      << "calibrating: the unit is known to be still";
  EXPECT_GT(max_speed, 0.05);
}

// Without a navigator (--method none, or a source the run flow cannot navigate) a unit has no position:
// it publishes its events and status but no state, which would show it at the entry point all along.
TEST(RecordPublish, NoNavigatorPublishesNoStates) {
  EXPECT_TRUE(record_states("none", "record-publish-none").empty());
}
