// The resend protocol (docs/telemetry.md, "Resend"): its messages, the server's planner (which seqs it
// asks for, when, and when it gives up), and a unit answering through a real mosquitto with the ACL of
// the docs (the command post may write a unit's resend topic, the unit reads only its own) from its
// in-memory history, from an archive that is a real run store, and with "gone" for what it lacks; and
// `serve` turning "gone" into known gaps in its store and API.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../src/app/serve_resend.hpp"
#include "http_client.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/incident_store.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/telemetry.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "serve_runner.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
namespace tel = memsnav::io::telemetry;
using memsnav::app::detail::ResendPlanner;
using memsnav::app::detail::ResendPolicy;
using memsnav::app::detail::SeqSet;
using memsnav::test::kIncidentLogins;
using memsnav::test::wait_for;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr std::int64_t kS = 1'000'000'000;

std::vector<tel::SeqRange> holes_of(const SeqSet& have, std::uint64_t top, const SeqSet& other = {}) {
  std::vector<tel::SeqRange> out;
  (void)have.holes(top, other, 100, 1'000'000, out);
  return out;
}

// A unit by hand, E2 of incident fire7, that has lost seqs 3, 4, 6 and 7: send() publishes 1, 2 and 5
// and announces 7 as its last; it answers every resend request with "gone" (a hole in the middle and
// one at the end).
class GoneUnit {
 public:
  explicit GoneUnit(const std::string& broker_url) : client_(io::parse_broker_url(broker_url), options(), callbacks()) {
    client_.start();
  }
  /// Subscribed to its resend topic, then the three states and the status published.
  bool send() {
    if (!wait_for([&] { return subscribed_.load(); }, 10s)) return false;
    for (const std::uint64_t seq : {1, 2, 5}) {
      tel::StateMessage m;
      m.unit = "E2";
      m.seq = seq;
      if (!client_.publish(tel::topic("fire7", "E2", tel::Channel::state), tel::encode(m), 1, false)) return false;
    }
    return client_.publish(tel::topic("fire7", "E2", tel::Channel::status),
                           tel::encode(tel::StatusMessage{"E2", true, 0, "connect", 7}), 1, false).has_value();
  }
  void stop() { client_.stop(); }
  std::atomic<int> asked{0};  ///< resend requests received

 private:
  static io::MqttOptions options() {
    io::MqttOptions o;
    o.username = "E2";
    o.password = kIncidentLogins.at("E2");
    return o;
  }
  io::MqttClient::Callbacks callbacks() {
    io::MqttClient::Callbacks cb;
    cb.on_connect = [this] { subscribed_ = client_.subscribe(tel::topic("fire7", "E2", tel::Channel::resend), 1); };
    cb.on_message = [this](const std::string& t, const std::string& p) {
      const auto in = tel::decode(t, p, "fire7");
      if (!in.resend) return;
      ++asked;
      client_.publish(tel::topic("fire7", "E2", tel::Channel::gone),
                      tel::encode(tel::GoneMessage{"E2", in.resend->ranges, 0}), 1, false);
    };
    return cb;
  }
  std::atomic<bool> subscribed_{false};
  io::MqttClient client_;
};

// serve on a fresh mosquitto with the request's steady clock (empty: the real one), logged in.
struct ResendServer {
  ResendServer(const char* name, std::function<std::int64_t()> steady_clock_ns)
      : dir(name),
        broker(dir.path(), kIncidentLogins),
        req(request(dir.path(), broker.url(), std::move(steady_clock_ns))),
        srv(req),
        cookie(memsnav::test::login_cookie(srv.port())) {}
  json get(const std::string& path) const { return memsnav::test::get_json(srv.port(), path, cookie); }
  /// The server subscribed at the broker (within 10 s).
  bool connected() const { return wait_for([&] { return get("/api/stats").value("broker_subscribed", false); }, 10s); }
  /// /api/units into `units` until it shows one unit for which ok(unit) holds (within 15 s).
  bool one_unit(json& units, const std::function<bool(const json&)>& ok) const {
    return wait_for([&] {
      units = get("/api/units");
      return units["units"].size() == 1 && ok(units["units"][0]);
    }, 15s);
  }

  memsnav::test::ScratchDir dir;
  memsnav::test::MosquittoBroker broker;
  memsnav::app::ServeRequest req;
  memsnav::test::ServeRunner srv;
  std::string cookie;

 private:
  static memsnav::app::ServeRequest request(const std::filesystem::path& dir, const std::string& url,
                                            std::function<std::int64_t()> steady_clock_ns) {
    auto r = memsnav::test::local_serve_request(dir, url, kIncidentLogins.at("command-post"));
    r.steady_clock_ns = std::move(steady_clock_ns);
    return r;
  }
};

}  // namespace

TEST(ResendMessages, RoundTripAndRefusals) {
  const tel::ResendRequest q{"E1", {{3, 9}, {12, 12}}, 1'766'000'000'000'000'000};
  const auto d = tel::decode_resend(tel::encode(q), "E1");
  ASSERT_TRUE(d) << d.detail;
  EXPECT_EQ(d.value->ranges, q.ranges);
  EXPECT_EQ(d.value->wall_ns, q.wall_ns);
  const auto g = tel::decode_gone(tel::encode(tel::GoneMessage{"E2", {{1, 100}}, 5}), "E2");
  ASSERT_TRUE(g);
  EXPECT_EQ(g.value->ranges.front().size(), 100u);
  // The channel's topic is one level under the unit, decoded by its topic.
  const auto in = tel::decode(tel::topic("fire7", "E1", tel::Channel::resend), tel::encode(q), "fire7");
  ASSERT_TRUE(in.resend.has_value());
  EXPECT_EQ(tel::decode(tel::topic("fire7", "E1", tel::Channel::gone), tel::encode(q), "fire7").gone->unit, "E1");
  // Refused: no ranges, reversed, seq 0, not pairs, too many, another unit.
  const auto reason = [](const json& ranges) {
    return tel::decode_resend(json{{"schema", 1}, {"unit", "E1"}, {"ranges", ranges}, {"wall_ns", 0}}.dump(), "E1").reason;
  };
  EXPECT_EQ(reason(json::array()), tel::Reject::bad_value);
  EXPECT_EQ(reason(json::array({json::array({5, 4})})), tel::Reject::bad_value);
  EXPECT_EQ(reason(json::array({json::array({0, 4})})), tel::Reject::bad_value);
  EXPECT_EQ(reason(json::array({json::array({-1, 4})})), tel::Reject::bad_value);
  EXPECT_EQ(reason(json::array({json::array({1, 2, 3})})), tel::Reject::bad_type);
  EXPECT_EQ(reason(json::array({"1-2"})), tel::Reject::bad_type);
  json many = json::array();
  for (int i = 0; i < 65; ++i) many.push_back(json::array({2 * i + 1, 2 * i + 1}));
  EXPECT_EQ(reason(many), tel::Reject::bad_value);
  EXPECT_EQ(tel::decode_resend(tel::encode(q), "E2").reason, tel::Reject::unit_mismatch);
  EXPECT_THROW(tel::encode(tel::ResendRequest{"E1", {}, 0}), std::invalid_argument);
  EXPECT_THROW(tel::encode(tel::GoneMessage{"E1", {{4, 3}}, 0}), std::invalid_argument);
  // The status carries the unit's highest seq; absent (a last will) stays absent.
  const auto st = tel::decode_status(tel::encode(tel::StatusMessage{"E1", true, 7, "connect", 1234}), "E1");
  ASSERT_TRUE(st);
  EXPECT_EQ(st.value->last_seq, std::optional<std::uint64_t>(1234));
  EXPECT_FALSE(tel::decode_status(tel::encode(tel::StatusMessage{"E1", false, 0, "will", {}}), "E1").value->last_seq);
  EXPECT_EQ(tel::decode_status(R"({"schema":1,"unit":"E1","status":"online","wall_ns":0,"last_seq":-3})", "E1").reason,
            tel::Reject::bad_value);
}

TEST(ResendPlanner, SeqSetMergesAndFindsHoles) {
  SeqSet s;
  for (const std::uint64_t q : {1, 2, 3, 7, 5, 6, 10}) s.insert(q);
  EXPECT_EQ(s.runs(), 3u);  // 1-3, 5-7, 10
  EXPECT_TRUE(s.contains(6));
  EXPECT_FALSE(s.contains(4));
  EXPECT_EQ(s.max(), 10u);
  EXPECT_EQ(holes_of(s, 12), (std::vector<tel::SeqRange>{{4, 4}, {8, 9}, {11, 12}}));
  s.insert(tel::SeqRange{4, 9});
  EXPECT_EQ(s.runs(), 1u);
  EXPECT_EQ(holes_of(s, 10), std::vector<tel::SeqRange>{});
  SeqSet given_up;
  given_up.insert(tel::SeqRange{12, 15});
  EXPECT_EQ(holes_of(s, 20, given_up), (std::vector<tel::SeqRange>{{11, 11}, {16, 20}}));
  EXPECT_EQ(s.missing_in({8, 14}), (std::vector<tel::SeqRange>{{11, 14}}));
  // The first holes are capped in ranges and seqs; the count is not.
  std::vector<tel::SeqRange> first;
  EXPECT_EQ(s.holes(1000, given_up, 2, 50, first), 1000u - 10u - 4u);
  EXPECT_EQ(first, (std::vector<tel::SeqRange>{{11, 11}, {16, 64}}));
}

TEST(ResendPlanner, AsksAfterGraceRetriesAndGivesUp) {
  ResendPlanner p(ResendPolicy{1 * kS, 2 * kS, 3});
  std::vector<ResendPlanner::Request> given_up;
  for (const std::uint64_t q : {1, 2, 3, 6, 7}) p.stored("E1", q);
  EXPECT_TRUE(p.due(0, given_up).empty()) << "a new hole waits the grace time (backfill may fill it)";
  EXPECT_EQ(p.view().at("E1").missing, 2u);
  auto r = p.due(kS, given_up);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].unit, "E1");
  EXPECT_EQ(r[0].ranges, (std::vector<tel::SeqRange>{{4, 5}}));
  EXPECT_TRUE(p.due(2 * kS, given_up).empty()) << "rate limit: one request per retry time";
  // A unit that announces a higher seq has a hole at the end too; filled seqs are not asked again.
  p.status("E1", true, 9);
  p.stored("E1", 4);
  r = p.due(3 * kS, given_up);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].ranges, (std::vector<tel::SeqRange>{{5, 5}, {8, 9}}));
  // "gone" for 8-9: given up (once), never asked again; a stored seq is not given up.
  EXPECT_EQ(p.gone("E1", {{6, 9}}), (std::vector<tel::SeqRange>{{8, 9}}));
  EXPECT_TRUE(p.gone("E1", {{8, 9}}).empty());
  // An offline unit is not asked (it cannot hear a clean-session subscription).
  p.status("E1", false, std::nullopt);
  EXPECT_TRUE(p.due(10 * kS, given_up).empty());
  p.status("E1", true, std::nullopt);
  // No answer: three requests without progress, then seq 5 is given up as "no_answer".
  int asked = 0;
  for (std::int64_t t = 11; t < 40 && given_up.empty(); t += 2) asked += static_cast<int>(p.due(t * kS, given_up).size());
  EXPECT_EQ(asked, 3);
  ASSERT_EQ(given_up.size(), 1u);
  EXPECT_EQ(given_up[0].ranges, (std::vector<tel::SeqRange>{{5, 5}}));
  EXPECT_EQ(p.view().at("E1").missing, 0u);
  EXPECT_EQ(p.view().at("E1").given_up, 3u);
  EXPECT_TRUE(p.due(60 * kS, given_up).empty());
  // A bogus tail (a seq far beyond what the unit produced) is given up whole once unanswered.
  p.stored("E1", 1'000'000);
  given_up.clear();
  for (std::int64_t t = 61; t < 100 && given_up.empty(); t += 2) (void)p.due(t * kS, given_up);
  ASSERT_EQ(given_up.size(), 1u);
  EXPECT_EQ(given_up[0].ranges, (std::vector<tel::SeqRange>{{10, 999'999}}));
  // A planner seeded from the store at a restart knows what is stored and what was given up.
  ResendPlanner q(ResendPolicy{0, kS, 3});
  q.seed("E2", {{1, 10}, {20, 30}}, {{11, 15}});
  r = q.due(0, given_up);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].ranges, (std::vector<tel::SeqRange>{{16, 19}}));
}

namespace {

// The command post's side of the protocol by hand: asks E1 for seqs and collects what comes back.
struct Asker {
  std::mutex mu;
  std::multiset<std::uint64_t> resent;   // seqs received on state/event after the request
  std::map<std::uint64_t, std::string> payloads;
  std::vector<tel::SeqRange> gone;
  std::atomic<bool> listening{false};
  std::unique_ptr<io::MqttClient> client;

  explicit Asker(const std::string& url) {
    io::MqttOptions o;
    o.username = "command-post";
    o.password = kIncidentLogins.at("command-post");
    io::MqttClient::Callbacks cb;
    cb.on_connect = [this] { listening = client->subscribe("memsnav/v1/fire7/+/+", 1); };
    cb.on_message = [this](const std::string& t, const std::string& p) {
      const auto in = tel::decode(t, p, "fire7");
      std::lock_guard<std::mutex> lock(mu);
      if (in.state) {
        resent.insert(in.state->seq);
        payloads[in.state->seq] = p;
      }
      if (in.event) resent.insert(in.event->seq);
      if (in.gone) gone.insert(gone.end(), in.gone->ranges.begin(), in.gone->ranges.end());
    };
    client = std::make_unique<io::MqttClient>(io::parse_broker_url(url), o, cb);
    client->start();
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mu);
    resent.clear();
    gone.clear();
  }
  bool ask(std::vector<tel::SeqRange> ranges) {
    return client->publish(tel::topic("fire7", "E1", tel::Channel::resend),
                           tel::encode(tel::ResendRequest{"E1", std::move(ranges), 0}), 1, false).has_value();
  }
  std::size_t count(std::uint64_t seq) {
    std::lock_guard<std::mutex> lock(mu);
    return resent.count(seq);
  }
  std::vector<tel::SeqRange> gone_ranges() {
    std::lock_guard<std::mutex> lock(mu);
    return gone;
  }
};

io::UnitTelemetryState walking(std::int64_t k) {
  io::UnitTelemetryState s;
  s.t_ns = k * 100'000'000;
  s.p_nb_n[0] = 0.1 * static_cast<double>(k);
  return s;
}

}  // namespace

TEST(ResendUnit, AnswersFromHistoryThenArchiveAndSaysGone) {
  memsnav::test::ScratchDir dir("resend-unit");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  Asker cp(broker.url());
  ASSERT_TRUE(wait_for([&] { return cp.listening.load(); }, 10s)) << broker.log();

  // The archive is a run store written as record --publish does (events of kind "telemetry"); the
  // unit keeps only the last 5 acknowledged messages in memory.
  const auto run = dir / "run.db";
  io::RunStoreWriter store(run);
  store.open(memsnav::Layout{{{"acc_x_counts", memsnav::Unit::counts}}}, memsnav::RecordingInfo{});
  io::MqttOptions login;
  login.password = kIncidentLogins.at("E1");
  io::UnitPublisher::Options opt;
  opt.incident = "fire7";
  opt.unit = "E1";
  opt.rate_hz = 0;
  opt.history_capacity = 5;
  opt.on_produced = [&store](const io::ProducedMessage& m) {
    store.add_event({m.t_ns, "telemetry",
                     json{{"seq", m.seq}, {"channel", m.channel == tel::Channel::event ? "event" : "state"},
                          {"payload", json::parse(m.payload)}}.dump()});
  };
  opt.archive = [&run](std::uint64_t from, std::uint64_t to) -> std::optional<std::vector<io::ProducedMessage>> {
    std::vector<io::ProducedMessage> out;
    for (const auto& e : io::read_run_events(run, "telemetry", from, to)) {
      const auto j = json::parse(e.detail_json);
      out.push_back({j["seq"].get<std::uint64_t>(), j["channel"] == "event" ? tel::Channel::event : tel::Channel::state,
                     e.t_ns, j["payload"].dump()});
    }
    return out;
  };
  io::UnitPublisher unit(io::parse_broker_url(broker.url()), login, opt);
  ASSERT_TRUE(wait_for([&] { return unit.connected(); }, 10s));
  unit.on_event(0, "start");
  for (std::int64_t k = 1; k < 40; ++k) unit.on_state(walking(k));
  ASSERT_TRUE(unit.flush(10s));
  store.flush();  // events are committed with the next transaction; a recorder's samples trigger it
  ASSERT_TRUE(wait_for([&] { return cp.count(40) == 1; }, 10s));
  EXPECT_EQ(unit.counters().history, 5u);
  std::map<std::uint64_t, std::string> original;
  {
    std::lock_guard<std::mutex> lock(cp.mu);
    original = cp.payloads;
  }
  // The run store reads back exactly what was sent, by seq.
  const auto back = io::read_run_events(run, "telemetry", 10, 12);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(json::parse(back[1].detail_json)["seq"], 11);

  cp.clear();
  // 1 (the start event) and 10-12 from the run store, 38-40 from memory, 50-60 never produced: ignored.
  ASSERT_TRUE(cp.ask({{1, 1}, {10, 12}, {38, 40}, {50, 60}}));
  ASSERT_TRUE(wait_for([&] { return unit.counters().answered == 7; }, 10s)) << unit.counters().answered;
  ASSERT_TRUE(wait_for([&] { return cp.count(1) + cp.count(10) + cp.count(11) + cp.count(12) + cp.count(38) +
                                        cp.count(39) + cp.count(40) == 7; }, 10s));
  {
    std::lock_guard<std::mutex> lock(cp.mu);
    for (const std::uint64_t q : {10, 11, 12, 38, 39, 40})
      EXPECT_EQ(cp.payloads[q], original[q]) << "seq " << q << " resent as it was first sent";
  }
  EXPECT_TRUE(cp.gone_ranges().empty());
  EXPECT_EQ(cp.count(50), 0u);
  EXPECT_EQ(unit.counters().resend_requests, 1u);

  // Without the archive's rows (a unit that lost them): "gone", as ranges.
  cp.clear();
  opt.history_capacity = 0;
  opt.archive = {};
  opt.on_produced = {};
  opt.unit = "E1";
  unit.stop(1s);
  io::UnitPublisher bare(io::parse_broker_url(broker.url()), login, opt);
  ASSERT_TRUE(wait_for([&] { return bare.connected(); }, 10s));
  for (std::int64_t k = 0; k < 10; ++k) bare.on_state(walking(k));
  ASSERT_TRUE(bare.flush(10s));
  ASSERT_TRUE(cp.ask({{2, 4}, {7, 7}}));
  ASSERT_TRUE(wait_for([&] { return cp.gone_ranges().size() == 2; }, 10s));
  EXPECT_EQ(cp.gone_ranges(), (std::vector<tel::SeqRange>{{2, 4}, {7, 7}}));
  EXPECT_EQ(bare.counters().gone, 4u);
}

TEST(ResendServe, GoneSeqsBecomeKnownGapsInTheStoreAndApi) {
  ResendServer server("resend-serve", {});
  ASSERT_TRUE(server.connected());
  GoneUnit unit(server.broker.url());
  ASSERT_TRUE(unit.send());
  json units;
  ASSERT_TRUE(server.one_unit(units, [](const json& u) { return u["gaps"].size() == 2; })) << units.dump();
  const auto& u = units["units"][0];
  EXPECT_EQ(u["gaps"][0]["from"], 3);
  EXPECT_EQ(u["gaps"][0]["to"], 4);
  EXPECT_EQ(u["gaps"][0]["reason"], "gone");
  EXPECT_EQ(u["gaps"][1]["from"], 6);
  EXPECT_EQ(u["gaps"][1]["to"], 7);
  ASSERT_TRUE(wait_for([&] { return server.get("/api/units")["units"][0]["missing"] == 0; }, 5s));
  const auto stats = server.get("/api/stats");
  EXPECT_EQ(stats["gap_seqs"], 4);
  EXPECT_GE(stats["resend_requests"].get<int>(), 1);
  // Given up means not asked again.
  const int asked_then = unit.asked;
  std::this_thread::sleep_for(2500ms);
  EXPECT_EQ(unit.asked, asked_then);
  unit.stop();
  server.srv.stop();
  // The store keeps the gaps (a restarted server seeds its planner with them: not asked for again).
  const io::IncidentStore store(server.req.db, "fire7");
  ASSERT_EQ(store.gaps("E2").size(), 2u);
  EXPECT_EQ(store.gaps("E2")[1].range, (tel::SeqRange{6, 7}));
}

// The planner's grace time runs on the request's steady clock: standing still, holes are seen but not
// asked for however long the server runs; one grace time (1 s, ResendPolicy) on, they are.
TEST(ResendServe, RequestsWaitForTheInjectedSteadyClock) {
  std::atomic<std::int64_t> steady_ns{0};
  ResendServer server("resend-clock", [&steady_ns] { return steady_ns.load(); });
  ASSERT_TRUE(server.connected());
  GoneUnit unit(server.broker.url());
  ASSERT_TRUE(unit.send());
  json units;
  ASSERT_TRUE(server.one_unit(units, [](const json& u) { return u["missing"] == 4; })) << units.dump();
  std::this_thread::sleep_for(2000ms);  // twice the grace time, on the real clocks
  EXPECT_EQ(unit.asked, 0);
  steady_ns += ResendPolicy{}.grace_ns;
  EXPECT_TRUE(wait_for([&] { return unit.asked > 0; }, 10s));
  unit.stop();
  server.srv.stop();
}

TEST(ServeClock, LoginEndsWhenTheInjectedSteadyClockPassesItsLifetime) {
  // Logins are timed on the steady clock the request injects, not on the wall clock.
  std::atomic<std::int64_t> steady_ns{0};
  ResendServer server("session-clock", [&steady_ns] { return steady_ns.load(); });
  ASSERT_FALSE(server.cookie.empty());
  EXPECT_FALSE(server.get("/api/stats").is_null());
  const auto lifetime_ns = static_cast<std::int64_t>(server.req.session_hours * 3600.0 * 1e9);
  steady_ns = lifetime_ns;  // the last instant of the login
  EXPECT_FALSE(server.get("/api/stats").is_null());
  steady_ns = lifetime_ns + 1;
  EXPECT_EQ(memsnav::test::http_request(server.srv.port(), "GET", "/api/stats", server.cookie).status, 401);
  // A new login works on the same clock.
  EXPECT_FALSE(memsnav::test::get_json(server.srv.port(), "/api/stats", memsnav::test::login_cookie(server.srv.port()))
                   .is_null());
  server.srv.stop();
}
