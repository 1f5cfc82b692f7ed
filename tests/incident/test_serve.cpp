// `memsnav serve` end to end: a real mosquitto (passwords + ACL), simulated units through UnitPublisher,
// app::serve in-process on a free port, the HTTP API read over loopback; hostile input counted.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <thread>

#include "cli_run.hpp"
#include "forked_child.hpp"
#include "http_client.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/incident_store.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "serve_runner.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
namespace tel = memsnav::io::telemetry;
namespace app = memsnav::app;
using memsnav::test::get_json;
using memsnav::test::http_request;
using memsnav::test::login_cookie;
using nlohmann::json;
using memsnav::test::wait_for;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

// app::serve on its own thread until destruction (tests/support/serve_runner.hpp) for incident fire7.
class ServeRunner : public memsnav::test::ServeRunner {
 public:
  ServeRunner(const std::string& broker, const std::filesystem::path& db, const std::filesystem::path& users,
              app::AlarmLimits limits = {})
      : memsnav::test::ServeRunner(request(broker, db, users, limits)) {}

 private:
  static app::ServeRequest request(const std::string& broker, const std::filesystem::path& db,
                                   const std::filesystem::path& users, app::AlarmLimits limits) {
    app::ServeRequest r;
    r.broker = broker;
    r.incident = "fire7";
    r.db = db;
    r.users = users;
    r.http_port = 0;
    r.mqtt_password = "cp-secret";
    r.limits = limits;
    return r;
  }
};

io::UnitPublisher make_unit(const std::string& url, const std::string& name) {
  io::MqttOptions o;
  o.password = kIncidentLogins.at(name);
  io::UnitPublisher::Options opt;
  opt.incident = "fire7";
  opt.unit = name;
  opt.navigator = "planar";
  opt.rate_hz = 0.0;
  return io::UnitPublisher(io::parse_broker_url(url), o, opt);
}

struct Incident {
  memsnav::test::ScratchDir dir{"serve"};
  memsnav::test::MosquittoBroker broker{dir.path(), kIncidentLogins};
  std::filesystem::path users = dir / "users";
  std::filesystem::path db = dir / "incident.db";
  Incident() { std::ofstream(users) << "# test users\n" << io::password_line("chief", "hose-42", 1000) << "\n"; }
};

// A unit walking east then standing still for `still_s` of data time (published faster than real time).
void walk_and_stand(io::UnitPublisher& p, double walk_s, double still_s, double dt = 0.1) {
  const int walk = static_cast<int>(std::lround(walk_s / dt)), still = static_cast<int>(std::lround(still_s / dt));
  for (int i = 0; i < walk + still; ++i) {
    const double t = i * dt, t_walk = std::min(i, walk - 1) * dt;
    io::UnitTelemetryState s;
    s.t_ns = static_cast<std::int64_t>(std::lround(t * 1e9));
    s.p_nb_n[1] = 1.2 * t_walk;  // n's y: the initial right
    s.heading_deg = 90;
    s.cov_xy_m2[0] = s.cov_xy_m2[2] = 0.01 + 0.002 * t_walk;
    s.still = i >= walk;
    p.on_state(s);
  }
}

bool has_alarm(const json& units, const std::string& unit, const std::string& kind) {
  for (const auto& u : units["units"])
    if (u["name"] == unit)
      for (const auto& a : u["alarms"])
        if (a == kind) return true;
  return false;
}

}  // namespace

TEST(Serve, UnitsTracksAlarmsBehindLogin) {
  Incident inc;
  ServeRunner srv(inc.broker.url(), inc.db, inc.users);
  const int port = srv.port();
  // Anonymous requests get 401 and no data; the page itself (no data) is public.
  const auto anon = http_request(port, "GET", "/api/units");
  EXPECT_EQ(anon.status, 401);
  EXPECT_EQ(anon.body.find("p_nb_n"), std::string::npos);
  EXPECT_EQ(http_request(port, "GET", "/api/units/E1/track").status, 401);
  EXPECT_EQ(http_request(port, "GET", "/api/events", "memsnav_session=forged").status, 401);
  EXPECT_EQ(http_request(port, "POST", "/login", "", R"({"user":"chief","password":"wrong"})").status, 401);
  const auto page = http_request(port, "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<svg id=\"plan\""), std::string::npos);
  EXPECT_EQ(http_request(port, "GET", "/app.js").status, 200);
  const std::string cookie = login_cookie(port);
  ASSERT_FALSE(cookie.empty());

  auto e1 = make_unit(inc.broker.url(), "E1");
  auto e2 = make_unit(inc.broker.url(), "E2");
  auto e3 = make_unit(inc.broker.url(), "E3");
  ASSERT_TRUE(wait_for([&] { return e1.connected() && e2.connected() && e3.connected(); }, 5s));
  e1.on_event(0, "start");
  walk_and_stand(e1, 10.0, 0.0);               // walking: no alarm
  walk_and_stand(e2, 3.0, 31.0);               // still 31 s of data time: motionless (NFPA 1982 PASS)
  e3.on_event(0, "alarm", {{"alarm", "man_down"}, {"active", true}});
  ASSERT_TRUE(e1.flush(5s) && e2.flush(5s) && e3.flush(5s));
  const auto produced = e1.counters().produced;

  json units;
  ASSERT_TRUE(wait_for([&] {
    units = get_json(port, "/api/units", cookie);
    return units.is_object() && units["units"].size() == 3 && has_alarm(units, "E2", "motionless") &&
           has_alarm(units, "E3", "man_down");
  }, 8s)) << units.dump();
  EXPECT_FALSE(has_alarm(units, "E1", "motionless"));
  for (const auto& u : units["units"]) EXPECT_TRUE(u["online"].get<bool>()) << u["name"];
  json track;
  ASSERT_TRUE(wait_for([&] {
    track = get_json(port, "/api/units/E1/track", cookie);
    return track.is_object() && track["rows"].size() == produced - 1;  // every state (the start event is not one)
  }, 5s)) << track.dump().substr(0, 300);
  const auto& last = track["rows"].back();
  EXPECT_NEAR(last[4].get<double>(), 1.2 * 9.9, 1e-9);  // y_m of the last state
  EXPECT_EQ(http_request(port, "GET", "/api/units/E9/track", cookie).status, 404);

  // A clean stop is "offline (stop)", not lost contact.
  e1.stop();
  ASSERT_TRUE(wait_for([&] {
    units = get_json(port, "/api/units", cookie);
    for (const auto& u : units["units"])
      if (u["name"] == "E1") return !u["online"].get<bool>() && u["status_reason"] == "stop";
    return false;
  }, 5s));
  EXPECT_FALSE(has_alarm(units, "E1", "lost_contact"));
}

TEST(Serve, HostileInputIsCountedAndHarmless) {
  Incident inc;
  ServeRunner srv(inc.broker.url(), inc.db, inc.users);
  const int port = srv.port();
  const std::string cookie = login_cookie(port);
  auto e1 = make_unit(inc.broker.url(), "E1");
  ASSERT_TRUE(wait_for([&] { return e1.connected(); }, 5s));
  walk_and_stand(e1, 2.0, 0.0);
  ASSERT_TRUE(e1.flush(5s));
  const auto good = e1.counters().produced;
  // The unit's own QoS-1 redeliveries (a slow machine, an emulator) are duplicates too: counted from
  // here, once every message of the walk is stored.
  ASSERT_TRUE(wait_for([&] { return get_json(port, "/api/units/E1/track", cookie)["rows"].size() == good; }, 10s));
  const auto reason_count = [](const json& st, const char* reason) {
    return st.is_object() && st.contains("rejections_total") ? st["rejections_total"].value(reason, 0) : 0;
  };
  const int duplicates_before = reason_count(get_json(port, "/api/stats", cookie), "duplicate");

  // E1's own login sending garbage on its own topics, and E2 writing under E1's name.
  io::MqttOptions o1;
  o1.username = "E1";
  o1.password = kIncidentLogins.at("E1");
  io::MqttClient raw(io::parse_broker_url(inc.broker.url()), o1, {});
  io::MqttOptions o2 = o1;
  o2.username = "E2";
  o2.password = kIncidentLogins.at("E2");
  io::MqttClient rogue(io::parse_broker_url(inc.broker.url()), o2, {});
  raw.start();
  rogue.start();
  ASSERT_TRUE(wait_for([&] { return raw.connected() && rogue.connected(); }, 5s));
  const std::string t = tel::topic("fire7", "E1", tel::Channel::state);
  tel::StateMessage m;
  m.unit = "E1";
  m.seq = 1;  // already stored: a duplicate
  const json valid = json::parse(tel::encode(m));
  auto with = [&](const char* key, const json& v) {
    json j = valid;
    j[key] = v;
    return j.dump();
  };
  raw.publish(t, "{this is not json", 1, false);
  raw.publish(t, with("schema", 99), 1, false);
  raw.publish(t, with("p_nb_n", json::array({1.0, nullptr, 0.0})), 1, false);
  raw.publish(t, with("pad", std::string(10000, 'x')), 1, false);  // oversize
  raw.publish(t, with("unit", "E2"), 1, false);                   // payload unit != topic unit
  raw.publish(t, valid.dump(), 1, false);                           // duplicate seq 1
  raw.publish("memsnav/v1/fire7/E1/gps", valid.dump(), 1, false);  // not a channel
  m.seq = 500;
  m.p_nb_n[0] = 1000;
  rogue.publish(t, tel::encode(m), 1, false);                       // ACL: E2 may not write as E1

  const char* const reasons[] = {"malformed", "wrong_schema", "not_finite", "oversize", "unit_mismatch", "bad_topic"};
  json stats;
  // Each hostile message has arrived once its reason is counted (a sum could be reached by redeliveries).
  ASSERT_TRUE(wait_for([&] {
    stats = get_json(port, "/api/stats", cookie);
    for (const char* reason : reasons)
      if (reason_count(stats, reason) < 1) return false;
    return reason_count(stats, "duplicate") > duplicates_before;
  }, 10s)) << stats.dump();
  for (const char* reason : reasons) EXPECT_EQ(reason_count(stats, reason), 1) << reason;
  EXPECT_EQ(reason_count(stats, "duplicate"), duplicates_before + 1);
  std::this_thread::sleep_for(300ms);
  const json track = get_json(port, "/api/units/E1/track", cookie);
  EXPECT_EQ(track["rows"].size(), good);  // nothing of the above was stored
  for (const auto& row : track["rows"]) EXPECT_LT(row[0].get<std::uint64_t>(), 500u);
  EXPECT_NE(http_request(port, "GET", "/api/units/..%2F..%2Fetc/track", cookie).status, 200);
}

TEST(Serve, LostContactFromLastWillAndRestartKeepsHistory) {
  Incident inc;
  std::uint64_t stored = 0;
  {
    // A unit process that dies without a clean disconnect, forked before the server's threads exist.
    memsnav::test::ForkedChild e3_process([&] {
      auto e3 = make_unit(inc.broker.url(), "E3");
      walk_and_stand(e3, 2.0, 0.0);
      e3.flush(3s);
      for (;;) std::this_thread::sleep_for(100ms);
    });
    ServeRunner srv(inc.broker.url(), inc.db, inc.users);
    const int port = srv.port();
    const std::string cookie = login_cookie(port);
    e3_process.go();
    json units;
    ASSERT_TRUE(wait_for([&] {
      units = get_json(port, "/api/units", cookie);
      return units.is_object() && units["units"].size() == 1 && units["units"][0]["samples"] == 20;
    }, 15s)) << units.dump();
    e3_process.kill();
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(wait_for([&] {
      units = get_json(port, "/api/units", cookie);
      return has_alarm(units, "E3", "lost_contact");
    }, 6s)) << units.dump();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
    stored = units["units"][0]["samples"].get<std::uint64_t>();
  }
  // The server restarts on the same store: the whole history and the open alarm are there.
  ServeRunner again(inc.broker.url(), inc.db, inc.users);
  const std::string cookie = login_cookie(again.port());
  const json units = get_json(again.port(), "/api/units", cookie);
  ASSERT_EQ(units["units"].size(), 1u);
  EXPECT_EQ(units["units"][0]["samples"].get<std::uint64_t>(), stored);
  EXPECT_TRUE(has_alarm(units, "E3", "lost_contact"));
  EXPECT_EQ(get_json(again.port(), "/api/units/E3/track", cookie)["rows"].size(), stored);
}

// Silence is timed on the injected steady clock: with it frozen, a wall clock stepped an hour back neither
// delays lost_contact nor, stepped an hour forward, raises it early. The alarm comes exactly when the
// steady clock passes silence_s after the last message, stamped with the (stepped) wall time.
TEST(ServeClock, SilenceAlarmFollowsTheSteadyClockNotAWallClockStep) {
  constexpr std::int64_t second_ns = 1'000'000'000, hour_ns = 3600 * second_ns;
  for (const std::int64_t step_ns : {-hour_ns, hour_ns}) {
    SCOPED_TRACE(step_ns < 0 ? "wall clock stepped back" : "wall clock stepped forward");
    memsnav::test::ScratchDir dir(step_ns < 0 ? "serve-silence-back" : "serve-silence-forward");
    memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
    std::atomic<std::int64_t> steady_ns{0}, wall_ns{1'766'000'000 * second_ns};
    auto req = memsnav::test::local_serve_request(dir.path(), broker.url(), kIncidentLogins.at("command-post"));
    req.steady_clock_ns = [&steady_ns] { return steady_ns.load(); };
    req.wall_clock_ns = [&wall_ns] { return wall_ns.load(); };
    memsnav::test::ServeRunner srv(req);
    const int port = srv.port();
    const std::string cookie = login_cookie(port);
    // E1 by hand (no will, nothing periodic): online, then states 1..3, every one received at steady 0.
    io::MqttOptions o;
    o.username = "E1";
    o.password = kIncidentLogins.at("E1");
    io::MqttClient e1(io::parse_broker_url(broker.url()), o, {});
    e1.start();
    ASSERT_TRUE(wait_for([&] { return e1.connected(); }, 5s));
    ASSERT_TRUE(e1.publish(tel::topic("fire7", "E1", tel::Channel::status),
                           tel::encode(tel::StatusMessage{"E1", true, 0, "connect", 3}), 1, false));
    for (std::uint64_t seq = 1; seq <= 3; ++seq) {
      tel::StateMessage m;
      m.unit = "E1";
      m.seq = seq;
      ASSERT_TRUE(e1.publish(tel::topic("fire7", "E1", tel::Channel::state), tel::encode(m), 1, false));
    }
    json units;
    ASSERT_TRUE(wait_for([&] {
      units = get_json(port, "/api/units", cookie);
      return units.is_object() && units["units"].size() == 1 && units["units"][0]["samples"] == 3 &&
             units["units"][0]["online"].get<bool>();
    }, 10s)) << units.dump();

    wall_ns += step_ns;
    const auto silence_ns = static_cast<std::int64_t>(std::llround(req.limits.silence_s * 1e9));
    steady_ns = silence_ns;  // silent exactly silence_s: not yet (the rule is "more than")
    std::this_thread::sleep_for(1000ms);  // ten batches, each with its silence check
    units = get_json(port, "/api/units", cookie);
    EXPECT_FALSE(has_alarm(units, "E1", "lost_contact")) << units.dump();
    steady_ns = silence_ns + 1;
    ASSERT_TRUE(wait_for([&] {
      units = get_json(port, "/api/units", cookie);
      return has_alarm(units, "E1", "lost_contact");
    }, 5s)) << units.dump();
    ASSERT_EQ(units["alarms"].size(), 1u) << units.dump();
    EXPECT_EQ(units["alarms"][0]["raised_ns"].get<std::int64_t>(), wall_ns.load());  // stamps stay wall time
    e1.stop();
    srv.stop();
  }
}

TEST(ServeCli, RefusesBadRequests) {
  memsnav::test::ScratchDir dir("serve-cli");
  const std::string db = (dir / "i.db").string();
  auto r = memsnav::test::run_memsnav("serve --broker http://x:1 --db " + db + " --incident fire7 --users /nonexistent");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_NE(r.out.find("--broker"), std::string::npos) << r.out;
  r = memsnav::test::run_memsnav("serve --broker mqtt://127.0.0.1:1 --db " + db + " --incident 'a/b'");
  EXPECT_EQ(r.rc, 64) << r.out;
  r = memsnav::test::run_memsnav("serve --broker mqtt://127.0.0.1:1 --db " + db + " --incident fire7 --users /nonexistent");
  EXPECT_EQ(r.rc, 2) << r.out;
  std::ofstream(dir / "pw") << "s3cret\n";
  r = memsnav::test::run_memsnav("user-add " + (dir / "users").string() + " chief --iterations 1000",
                                 {memsnav::test::Streams::merged, "", (dir / "pw").string()});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(io::UsersFile::load(dir / "users").check("chief", "s3cret"));
  EXPECT_FALSE(io::UsersFile::load(dir / "users").check("chief", "s3cret "));
}

TEST(Serve, TlsOnBrokerAndHttps) {
  memsnav::test::ScratchDir dir("serve-tls");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins, /*tls=*/true);
  auto req = memsnav::test::local_serve_request(dir.path(), "mqtts://127.0.0.1:" + std::to_string(broker.tls_port()),
                                                kIncidentLogins.at("command-post"));
  req.mqtt_ca_file = broker.cert_file();
  req.tls_cert = broker.cert_file();
  req.tls_key = broker.key_file();
  std::atomic<bool> stop{false};
  req.should_stop = [&] { return stop.load(); };
  std::promise<int> ready;
  req.on_ready = [&](int port) { ready.set_value(port); };
  std::atomic<bool> subscribed{false};  // E1 publishes right away: the server must be subscribed first
  req.on_subscribed = [&] { subscribed = true; };
  std::thread server([&] { app::serve(req); });
  const int port = ready.get_future().get();
  EXPECT_TRUE(wait_for([&] { return subscribed.load(); }, 10s)) << "no SUBACK from the broker";

  io::MqttOptions o;
  o.password = kIncidentLogins.at("E1");
  o.ca_file = broker.cert_file();
  io::UnitPublisher e1(io::parse_broker_url(req.broker), o, {"fire7", "E1", "", 0.0, 100, 10.0, {}, 0, {}, {}});
  ASSERT_TRUE(wait_for([&] { return e1.connected(); }, 8s)) << broker.log();
  walk_and_stand(e1, 1.0, 0.0);
  EXPECT_TRUE(e1.flush(5s));

  const std::string base = "curl -s --cacert '" + broker.cert_file().string() + "' https://127.0.0.1:" + std::to_string(port);
  auto curl = [&](const std::string& args) {
    std::string out;
    FILE* p = ::popen((base + args + " 2>&1").c_str(), "r");
    char buf[4096];
    while (p && std::fgets(buf, sizeof buf, p)) out += buf;
    if (p) ::pclose(p);
    return out;
  };
  EXPECT_NE(curl("/api/units -o /dev/null -w '%{http_code}'").find("401"), std::string::npos);
  const std::string jar = (dir / "jar").string();
  const std::string login = curl("/login -c '" + jar + "' -H 'Content-Type: application/json' -d '{\"user\":\"chief\",\"password\":\"hose-42\"}'");
  EXPECT_NE(login.find("\"user\":\"chief\""), std::string::npos) << login;
  std::string units;
  EXPECT_TRUE(wait_for([&] {
    units = curl("/api/units -b '" + jar + "'");
    return units.find("\"samples\":10") != std::string::npos;
  }, 5s)) << units;
  // Plain HTTP on the HTTPS port is refused.
  EXPECT_EQ(http_request(port, "GET", "/api/units", "", "", 1 << 20, 2000).status, 0);
  e1.stop();
  stop = true;
  server.join();
}
