// `memsnav record --publish`: a simulated unit records into its run store and publishes its telemetry to
// a real mosquitto (passwords + ACL); a command-post subscriber checks that every message the recorder
// says it produced arrived once, in seq order, with the run's start and stop events and the final
// offline status.
#include <gtest/gtest.h>

#include <chrono>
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
}

TEST(RecordPublish, BadPublishOptionsAreUsageErrors) {
  memsnav::test::ScratchDir dir{"record-publish-bad"};
  const auto out = (dir / "x.db").string();
  const auto bad_url = run_memsnav("record --source sim:stationary --fast --duration 1 --publish http://h:1 --unit E1"
                                   " --incident fire7 --out '" + out + "'");
  EXPECT_EQ(bad_url.rc, 64) << bad_url.out;
  EXPECT_NE(bad_url.out.find("--publish"), std::string::npos) << bad_url.out;
  const auto bad_unit = run_memsnav("record --source sim:stationary --fast --duration 1 --publish mqtt://127.0.0.1:1"
                                    " --unit 'E 1' --incident fire7 --out '" + out + "'");
  EXPECT_EQ(bad_unit.rc, 64) << bad_unit.out;
  EXPECT_NE(bad_unit.out.find("--unit"), std::string::npos) << bad_unit.out;
  const auto no_publish = run_memsnav("record --source sim:stationary --fast --duration 1 --unit E1 --out '" + out + "'");
  EXPECT_NE(no_publish.rc, 0) << no_publish.out;
  EXPECT_FALSE(std::filesystem::exists(out)) << "a refused request creates no run";
}
