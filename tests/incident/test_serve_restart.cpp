// `memsnav serve` killed with SIGKILL while units publish, restarted on the same --db (issue 11, faults):
// the server runs as a child process (fork + exec of MEMSNAV_EXE, argv built before the fork: the test
// process has threads by then), two units publish through a real mosquitto all along, and the kill lands
// in the middle of a store transaction. Checked: the store opens, every state stored before the kill is
// still served, the units never notice (the broker acknowledges them while the server is down), the
// restarted server receives every state published while it was down (its persistent MQTT session: the
// broker queued them), and no state is missing at all: those the killed server had received
// (libmosquitto acknowledges a QoS 1 message on receipt) but not committed come back from its journal
// (src/app/serve.cpp). A torn journal record left by an earlier crash is ignored. Logins are in memory:
// a session cookie does not survive the restart.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "http_client.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
using memsnav::test::ChildProcess;
using memsnav::test::get_json;
using memsnav::test::http_request;
using memsnav::test::wait_for;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::set<std::uint64_t> track_seqs(int port, const std::string& cookie, const std::string& unit) {
  std::set<std::uint64_t> out;
  const auto t = get_json(port, "/api/units/" + unit + "/track", cookie);
  if (t.is_object())
    for (const auto& row : t["rows"]) out.insert(row[0].get<std::uint64_t>());
  return out;
}

}  // namespace

TEST(ServeRestart, KilledWhileUnitsPublishReopensWithHistoryAndReceivesTheRest) {
  memsnav::test::ScratchDir dir{"serve-restart"};
  memsnav::test::MosquittoBroker broker{dir.path(), kIncidentLogins};
  std::ofstream(dir / "users") << io::password_line("chief", "hose-42", 1000) << "\n";
  std::ofstream(dir / "cp.pw") << kIncidentLogins.at("command-post") << "\n";
  const auto db = dir / "incident.db";
  const auto log = dir / "serve.log";
  std::ofstream(db.string() + ".inbox-a") << "torn";  // shorter than a record header
  const auto start_serve = [&](int port) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{"serve", "--broker", broker.url(), "--http", "127.0.0.1:" + std::to_string(port), "--db",
                                 db.string(), "--incident", "fire7", "--users", (dir / "users").string(),
                                 "--mqtt-password-file", (dir / "cp.pw").string()},
        log);
  };
  const auto serve_log = [&] {
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  const auto ready = [&](int port, std::string& cookie) {
    if (!wait_for([&] { return memsnav::test::port_open(port); }, 10s)) return false;
    cookie = memsnav::test::login_cookie(port);
    return wait_for([&] { return get_json(port, "/api/stats", cookie).value("broker_subscribed", false); }, 10s);
  };

  const int port1 = memsnav::test::free_loopback_port();
  auto serve = start_serve(port1);
  std::string cookie;
  ASSERT_TRUE(ready(port1, cookie)) << serve_log();

  // Two units at 20 Hz in real time for the whole test; seq k+1 is the k-th state (no events).
  std::vector<std::unique_ptr<io::UnitPublisher>> units;
  for (const std::string name : {"E1", "E2"}) {
    io::MqttOptions o;
    o.password = kIncidentLogins.at(name);
    io::UnitPublisher::Options opt;
    opt.incident = "fire7";
    opt.unit = name;
    opt.rate_hz = 0;
    units.push_back(std::make_unique<io::UnitPublisher>(io::parse_broker_url(broker.url()), o, opt));
  }
  ASSERT_TRUE(wait_for([&] { return units[0]->connected() && units[1]->connected(); }, 10s));
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::vector<std::int64_t> published_wall_ns;  // per k
  std::thread publisher([&] {
    for (long k = 0; !stop; ++k) {
      io::UnitTelemetryState s;
      s.t_ns = k * 50'000'000;
      s.p_nb_n[0] = 0.05 * static_cast<double>(k);  // walking, so no motionless alarm
      {
        std::lock_guard<std::mutex> lock(mu);
        published_wall_ns.push_back(wall_ns());
      }
      for (auto& u : units) u->on_state(s);
      std::this_thread::sleep_for(50ms);
    }
  });
  struct StopGuard {
    std::atomic<bool>& stop;
    std::thread& t;
    ~StopGuard() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } guard{stop, publisher};

  ASSERT_TRUE(wait_for([&] { return track_seqs(port1, cookie, "E1").size() >= 40; }, 10s)) << serve_log();
  const auto before_e1 = track_seqs(port1, cookie, "E1"), before_e2 = track_seqs(port1, cookie, "E2");
  // The wait above returns right after a store commit (rows only appear then); kill in the middle of
  // the next transaction instead, where the server holds received but uncommitted states.
  std::this_thread::sleep_for(70ms);
  const std::int64_t kill_ns = wall_ns();
  serve->kill();
  const auto acked_at_kill = units[0]->counters().acknowledged;
  std::this_thread::sleep_for(2s);  // units keep publishing while no server runs
  EXPECT_GE(units[0]->counters().acknowledged, acked_at_kill + 30) << "the broker acknowledges while the server is down";

  const int port2 = memsnav::test::free_loopback_port();
  serve = start_serve(port2);
  const std::string old_cookie = cookie;
  ASSERT_TRUE(ready(port2, cookie)) << serve_log();
  EXPECT_EQ(http_request(port2, "GET", "/api/units", old_cookie).status, 401) << "a login does not survive the restart";
  // The history: every state served before the kill is served again.
  const auto after_e1 = track_seqs(port2, cookie, "E1"), after_e2 = track_seqs(port2, cookie, "E2");
  for (const auto seq : before_e1) EXPECT_TRUE(after_e1.count(seq)) << "E1 seq " << seq << " lost from the store";
  for (const auto seq : before_e2) EXPECT_TRUE(after_e2.count(seq)) << "E2 seq " << seq << " lost from the store";

  std::this_thread::sleep_for(1s);
  stop = true;
  publisher.join();
  for (auto& u : units) ASSERT_TRUE(u->flush(10s));
  const std::uint64_t produced = units[0]->counters().produced;
  ASSERT_EQ(units[1]->counters().produced, produced);
  ASSERT_EQ(published_wall_ns.size(), produced);
  for (const std::string unit : {"E1", "E2"}) {
    std::set<std::uint64_t> seqs;
    ASSERT_TRUE(wait_for([&] {
      seqs = track_seqs(port2, cookie, unit);
      return !seqs.empty() && *seqs.rbegin() == produced;
    }, 10s)) << unit << serve_log();
    std::this_thread::sleep_for(300ms);  // whatever the broker still had queued
    seqs = track_seqs(port2, cookie, unit);
    std::vector<std::uint64_t> missing;
    for (std::uint64_t s = 1; s <= produced; ++s)
      if (!seqs.count(s)) missing.push_back(s);
    std::printf("[ restart  ] %s: %llu states published, %zu stored, %zu missing\n", unit.c_str(),
                static_cast<unsigned long long>(produced), seqs.size(), missing.size());
    for (const auto s : missing) {
      const double before_kill_ms = static_cast<double>(kill_ns - published_wall_ns[s - 1]) * 1e-6;
      ADD_FAILURE() << unit << " seq " << s << " missing, published " << before_kill_ms << " ms before the kill";
    }
  }
  const auto units_json = get_json(port2, "/api/units", cookie);
  ASSERT_EQ(units_json["units"].size(), 2U);
  for (const auto& u : units_json["units"]) EXPECT_TRUE(u["online"].get<bool>()) << u["name"];
}
