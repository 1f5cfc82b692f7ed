// Incident store: dedupe on (unit, seq), alarms, rejection counters, crash safety (kill -9 mid-write).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "memsnav/app/incident_alarms.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/incident_store.hpp"
#include "scratch.hpp"

namespace io = memsnav::io;
namespace tel = memsnav::io::telemetry;

namespace {
tel::StateMessage state(const std::string& unit, std::uint64_t seq, bool still = false, double var = 0.01) {
  tel::StateMessage m;
  m.unit = unit;
  m.seq = seq;
  m.t_ns = static_cast<std::int64_t>(seq) * 100'000'000;
  m.p_nb_n[0] = static_cast<double>(seq);
  m.cov_xy_m2[0] = m.cov_xy_m2[2] = var;
  m.still = still;
  return m;
}
}  // namespace

TEST(IncidentStore, DedupesOutOfOrderAndKeepsSeqOrder) {
  memsnav::test::ScratchDir dir("istore");
  io::IncidentStore s(dir / "i.db", "fire7");
  s.begin();
  for (std::uint64_t q : {1, 2, 5, 3, 4, 2, 5}) s.add_state(state("E1", q), 1000 + static_cast<std::int64_t>(q), false);
  s.commit();
  EXPECT_FALSE(s.add_state(state("E1", 3), 2000, true));
  EXPECT_TRUE(s.add_state(state("E2", 3), 2000, true));  // seq is per unit
  const auto t = s.track("E1");
  ASSERT_EQ(t.size(), 5u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i].state.seq, i + 1);
  EXPECT_EQ(s.track("E1", 3).size(), 2u);
  const auto units = s.units();
  ASSERT_EQ(units.size(), 2u);
  EXPECT_EQ(units[0].samples, 5u);
  ASSERT_TRUE(units[0].latest);
  EXPECT_EQ(units[0].latest->state.seq, 5u);
  s.count_rejection(tel::Reject::malformed, "E1");
  s.count_rejection(tel::Reject::malformed, "");
  const auto id = s.raise_alarm("E1", "motionless", 5, "still");
  EXPECT_EQ(s.alarms(true).size(), 1u);
  s.clear_alarm(id, 9);
  EXPECT_TRUE(s.alarms(true).empty());
  ASSERT_EQ(s.alarms(false).size(), 1u);
  EXPECT_EQ(*s.alarms(false)[0].cleared_ns, 9);
  ASSERT_EQ(s.rejections().size(), 1u);
  EXPECT_EQ(s.rejections()[0].second, 2u);
}

TEST(IncidentStore, RefusesAnotherIncidentsStoreAndNonStores) {
  memsnav::test::ScratchDir dir("istore2");
  { io::IncidentStore s(dir / "i.db", "fire7"); }
  EXPECT_THROW(io::IncidentStore(dir / "i.db", "fire8"), memsnav::InputError);
  std::ofstream(dir / "text.db") << "not a database at all, just some text that is long enough to look like a file\n";
  EXPECT_THROW(io::IncidentStore(dir / "text.db", "fire7"), memsnav::InputError);
}

TEST(IncidentStore, SurvivesKillNineMidWrite) {
  memsnav::test::ScratchDir dir("istore-kill");
  const auto path = dir / "i.db";
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(pipefd[0]);
    io::IncidentStore s(path, "fire7");
    for (std::uint64_t batch = 0;; ++batch) {  // 100-state transactions, reported after each commit
      s.begin();
      for (std::uint64_t i = 1; i <= 100; ++i) s.add_state(state("E1", batch * 100 + i), 1, false);
      s.commit();
      const std::uint64_t committed = (batch + 1) * 100;
      (void)!::write(pipefd[1], &committed, sizeof committed);
    }
  }
  ::close(pipefd[1]);
  std::uint64_t committed = 0, v = 0;
  while (committed < 3000 && ::read(pipefd[0], &v, sizeof v) == sizeof v) committed = v;
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  while (::read(pipefd[0], &v, sizeof v) == sizeof v) committed = v;  // reports sent before the kill
  ::close(pipefd[0]);
  io::IncidentStore s(path, "fire7");
  const auto n = s.total_states();
  EXPECT_GE(n, committed);           // everything reported committed is there
  EXPECT_EQ(n % 100, 0u);            // and no partial transaction
  EXPECT_EQ(s.track("E1").back().state.seq, n);
}

TEST(AlarmMonitor, Rules) {
  memsnav::app::AlarmMonitor mon({30.0, 5.0, 10.0});
  const std::int64_t s = 1'000'000'000;
  std::vector<memsnav::app::AlarmChange> all;
  auto feed = [&](const std::vector<memsnav::app::AlarmChange>& c) { all.insert(all.end(), c.begin(), c.end()); };
  // Still from data time 0.1 s: alarm exactly when 30 s are reached, not before.
  for (std::uint64_t q = 1; q <= 300; ++q) feed(mon.on_state(state("E1", q, true), 1));
  EXPECT_TRUE(all.empty());
  feed(mon.on_state(state("E1", 301, true), 1));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].kind, "motionless");
  EXPECT_TRUE(all[0].active);
  feed(mon.on_state(state("E1", 100, false), 1));  // an old backfilled moving state changes nothing
  EXPECT_EQ(mon.active("E1").count("motionless"), 1u);
  feed(mon.on_state(state("E1", 302, false), 1));
  EXPECT_EQ(mon.active("E1").count("motionless"), 0u);
  // Divergence: 1-sigma 11 m > 10 m.
  feed(mon.on_state(state("E1", 303, false, 121.0), 1));
  EXPECT_EQ(mon.active("E1").count("divergence"), 1u);
  // Silence: lost contact after 5 s, cleared by the next message.
  EXPECT_TRUE(mon.tick(5 * s + 1).empty());
  EXPECT_EQ(mon.tick(5 * s + 2).size(), 1u);
  EXPECT_EQ(mon.active("E1").count("lost_contact"), 1u);
  feed(mon.on_state(state("E1", 304, false), 6 * s));
  EXPECT_EQ(mon.active("E1").count("lost_contact"), 0u);
  // A clean stop is not lost contact; a last will is.
  mon.on_status({"E1", false, 0, "stop", {}}, 7 * s);
  EXPECT_TRUE(mon.tick(60 * s).empty());
  mon.on_status({"E2", true, 0, "connect", {}}, 7 * s);
  const auto will = mon.on_status({"E2", false, 0, "will", {}}, 8 * s);
  ASSERT_EQ(will.size(), 1u);
  EXPECT_EQ(will[0].kind, "lost_contact");
  // A unit's own alarm event.
  tel::EventMessage e{"E3", 1, 0, 0, "alarm", {{"alarm", "man_down"}, {"active", true}}};
  EXPECT_EQ(mon.on_event(e, 9 * s).size(), 1u);
  e.detail["active"] = false;
  e.seq = 2;
  mon.on_event(e, 9 * s);
  EXPECT_TRUE(mon.active("E3").empty());
}

// Silence runs on the steady time the monitor is given (a clock that may start at 0), more than silence_s
// after the last contact; a restarted server seeds the last contact from a wall stamp in its store.
TEST(AlarmMonitor, SilenceOnTheSteadyClock) {
  using memsnav::app::steady_of_wall_stamp;
  constexpr std::int64_t s = 1'000'000'000, hour = 3600 * s, wall = 1'766'000'000 * s, limit = 5 * s;
  {
    memsnav::app::AlarmMonitor mon({30.0, 5.0, 10.0});
    mon.on_state(state("E1", 1), 0);  // contact at steady 0 counts (not "never heard from")
    EXPECT_TRUE(mon.tick(limit).empty());
    const auto c = mon.tick(limit + 1);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0].kind, "lost_contact");
    EXPECT_EQ(c[0].detail, "silent for 5.0 s");
    // A contact older than the last one known (a late message handled after a newer one) does not
    // move the last contact back.
    mon.on_state(state("E1", 2), 10 * s);
    mon.on_event({"E1", 3, 0, 0, "note", {}}, 8 * s);
    EXPECT_TRUE(mon.tick(10 * s + limit).empty());
    EXPECT_EQ(mon.tick(10 * s + limit + 1).size(), 1u);
  }
  // The stamp-to-steady rule: as long ago as the wall clock says, never in the future.
  EXPECT_EQ(steady_of_wall_stamp(wall - 3 * s, wall, 100 * s), 97 * s);
  EXPECT_EQ(steady_of_wall_stamp(wall, wall, 100 * s), 100 * s);
  EXPECT_EQ(steady_of_wall_stamp(wall + hour, wall, 100 * s), 100 * s);
  // A restart on a store whose last contact of E1 is stamped `wall`, the new process's steady clock at 7 s:
  // 2 s later by a right wall clock; after the wall clock was stepped an hour back (the stamp is ahead of
  // it: counts as now); and an hour forward (a restart cannot tell that from an hour of downtime).
  struct Case {
    std::int64_t now_wall_ns, alarm_at_steady_ns;
  };
  for (const Case& k : {Case{wall + 2 * s, 7 * s - 2 * s + limit + 1}, Case{wall - hour, 7 * s + limit + 1},
                        Case{wall + hour, 7 * s - hour + limit + 1}}) {
    memsnav::app::AlarmMonitor mon({30.0, 5.0, 10.0});
    mon.seed("E1", steady_of_wall_stamp(wall, k.now_wall_ns, 7 * s), true, {});
    EXPECT_TRUE(mon.tick(k.alarm_at_steady_ns - 1).empty()) << k.now_wall_ns - wall;
    EXPECT_EQ(mon.tick(k.alarm_at_steady_ns).size(), 1u) << k.now_wall_ns - wall;
  }
  // A unit seeded offline after a clean stop stays quiet; one seeded in lost contact stays in it.
  memsnav::app::AlarmMonitor mon({30.0, 5.0, 10.0});
  mon.seed("E2", 0, false, {});
  mon.seed("E3", 0, false, {"lost_contact"});
  EXPECT_TRUE(mon.tick(hour).empty());
  EXPECT_EQ(mon.active("E3").count("lost_contact"), 1u);
}
