// The broker SIGKILLed and restarted mid-incident (issue 11, faults): units reconnect and backfill, and
// the command post's store ends with every message the units produced. A real mosquitto (passwords, the
// ACL of docs/telemetry.md, persistence with autosave_interval 1), `memsnav serve` as a child process,
// three UnitPublisher units publishing fast from one thread; each trial is a fresh incident. The kill
// comes while the command post lags (SIGSTOPped for 0.3 s, as a busy or swapping laptop would): the
// broker has acknowledged (PUBACK) to the units what it holds for the server, and those messages die
// with it. They come back only through the server's resend requests for the gaps it sees
// (docs/telemetry.md, "Resend"); before that protocol every trial lost some (see the report printed).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "http_client.hpp"
#include "memsnav/io/incident_store.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
using memsnav::test::get_json;
using memsnav::test::http_request;
using memsnav::test::kIncidentLogins;
using memsnav::test::wait_for;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

const std::vector<std::string> kUnits = {"E1", "E2", "E3"};

struct TrialResult {
  std::uint64_t produced = 0;  // per unit (all three publish in lockstep)
  std::size_t missing = 0;     // over all units, after the wait
  std::size_t duplicates = 0;  // stored more than once (impossible by the store's key, checked anyway)
};

// Stored seqs (states and events) of a unit; counts a seq seen twice in `duplicates`.
std::set<std::uint64_t> stored_seqs(const io::IncidentStore& store, const std::string& unit, std::size_t& duplicates) {
  std::set<std::uint64_t> out;
  for (const auto& s : store.track(unit))
    if (!out.insert(s.state.seq).second) ++duplicates;
  for (const auto& e : store.events(unit, 1'000'000))
    if (!out.insert(e.event.seq).second) ++duplicates;
  return out;
}

// One incident: units publish at ~200 Hz each; the server freezes, the broker is SIGKILLed, the server
// thaws, the broker restarts on the same port and persistence file; the units go on publishing, then stop
// producing and stay connected (a live unit answers resend requests) until the store is complete or
// `settle` passed.
TrialResult run_trial(int trial, std::chrono::milliseconds settle) {
  memsnav::test::ScratchDir dir("broker-kill");
  std::ofstream(dir / "users") << io::password_line("chief", "hose-42", 1000) << "\n";
  std::ofstream(dir / "cp.pw") << kIncidentLogins.at("command-post") << "\n";
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  const int port = memsnav::test::free_loopback_port();
  const auto db = dir / "incident.db";
  memsnav::test::ChildProcess serve({"serve", "--broker", broker.url(), "--http", "127.0.0.1:" + std::to_string(port),
                                     "--db", db.string(), "--incident", "fire7", "--users", (dir / "users").string(),
                                     "--mqtt-password-file", (dir / "cp.pw").string()},
                                    dir / "serve.log");
  EXPECT_TRUE(wait_for([&] { return memsnav::test::port_open(port); }, 10s));
  const std::string cookie = memsnav::test::login_cookie(port);
  // Subscribed (SUBACK), not only connected: a first start has no broker session to queue for it.
  EXPECT_TRUE(wait_for([&] { return get_json(port, "/api/stats", cookie).value("broker_subscribed", false); }, 10s));

  std::vector<std::unique_ptr<io::UnitPublisher>> units;
  for (const auto& name : kUnits) {
    io::MqttOptions o;
    o.password = kIncidentLogins.at(name);
    io::UnitPublisher::Options opt;
    opt.incident = "fire7";
    opt.unit = name;
    opt.rate_hz = 0;
    opt.history_capacity = 10'000;  // as the app's units (run --publish) keep
    units.push_back(std::make_unique<io::UnitPublisher>(io::parse_broker_url(broker.url()), o, opt));
  }
  EXPECT_TRUE(wait_for([&] {
    for (const auto& u : units)
      if (!u->connected()) return false;
    return true;
  }, 10s));

  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    for (std::int64_t k = 0; !stop; ++k) {
      io::UnitTelemetryState s;
      s.t_ns = k * 5'000'000;
      s.p_nb_n[0] = 0.01 * static_cast<double>(k);  // walking: no motionless alarm
      for (auto& u : units) {
        if (k == 0) u->on_event(0, "start");
        else if (k % 97 == 0) u->on_event(s.t_ns, "note", {{"k", k}});  // events share the seq counter
        else u->on_state(s);
      }
      std::this_thread::sleep_for(5ms);
    }
  });
  // Kill while the stream runs at full pace, after at least one autosave of the server's session, with
  // the server frozen: the broker queues for it (20 in flight, the rest in memory) and acknowledges the
  // units all the same.
  std::this_thread::sleep_for(1200ms + 100ms * trial);
  serve.signal(SIGSTOP);
  std::this_thread::sleep_for(300ms);
  broker.kill();
  serve.signal(SIGCONT);
  std::this_thread::sleep_for(300ms);
  broker.start();
  std::this_thread::sleep_for(1500ms);
  stop = true;
  publisher.join();

  TrialResult r;
  r.produced = units[0]->next_seq() - 1;
  for (const auto& u : units) EXPECT_EQ(u->next_seq() - 1, r.produced);
  for (const auto& u : units) EXPECT_TRUE(u->flush(20s)) << "unacknowledged: " << u->counters().pending;
  // Wait until every unit's store holds seq 1..produced (or settle passes).
  const auto complete = [&] {
    const auto j = get_json(port, "/api/units", cookie);
    std::size_t done = 0;
    for (const auto& u : j.value("units", json::array()))
      if (u.value("samples", 0ULL) + u.value("events", 0ULL) == r.produced && u.value("last_seq", 0ULL) == r.produced)
        ++done;
    return done == kUnits.size();
  };
  wait_for(complete, settle);
  const auto stats = get_json(port, "/api/stats", cookie);
  EXPECT_EQ(serve.terminate(10s), 0) << "a clean stop";
  std::uint64_t answered = 0;
  for (const auto& u : units) answered += u->counters().answered;
  for (auto& u : units) u->stop(100ms);

  const io::IncidentStore store(db, "fire7");
  for (const auto& name : kUnits) {
    const auto seqs = stored_seqs(store, name, r.duplicates);
    std::string gaps;
    for (std::uint64_t q = 1; q <= r.produced; ++q) {
      if (seqs.count(q)) continue;
      ++r.missing;
      if (gaps.size() < 300) gaps += " " + std::to_string(q);
    }
    if (!gaps.empty()) ADD_FAILURE() << "trial " << trial << " " << name << " missing seq:" << gaps;
    EXPECT_TRUE(seqs.empty() || *seqs.rbegin() <= r.produced);
  }
  EXPECT_TRUE(store.gaps().empty()) << "a live unit has every seq: nothing is given up";
  std::printf("[ broker-kill ] trial %d: %llu messages per unit, %zu missing over %zu units, %zu duplicates; "
              "%llu resend requests, %llu messages re-sent on request, %llu duplicates dropped\n",
              trial, static_cast<unsigned long long>(r.produced), r.missing, kUnits.size(), r.duplicates,
              static_cast<unsigned long long>(stats.value("resend_requests", 0ULL)),
              static_cast<unsigned long long>(answered), static_cast<unsigned long long>(stats.value("duplicates", 0ULL)));
  return r;
}

}  // namespace

TEST(BrokerKill, StoreEndsWithEverySeqOfEveryUnit) {
  std::size_t missing = 0, duplicates = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const auto r = run_trial(trial, 15s);
    missing += r.missing;
    duplicates += r.duplicates;
    EXPECT_GT(r.produced, 300u);
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(duplicates, 0u);
}
