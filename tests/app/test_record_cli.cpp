// `memsnav record` end to end through the built executable: the run database it leaves, the
// `committed N` lines, the summary, errors, real-time pacing of replay:, standalone processing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "memsnav/io/run_store.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;
using memsnav::test::Streams;

namespace {

std::string bundled_csv() { return memsnav::test::sample_run_csv().string(); }

std::vector<std::uint64_t> committed_lines(const std::string& out) {
  std::vector<std::uint64_t> v;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("committed ", 0) == 0) v.push_back(std::stoull(line.substr(10)));
  return v;
}

std::string line_starting(const std::string& out, const std::string& prefix) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) return line;
  return {};
}

}  // namespace

TEST(RecordCli, SimulatorRunHoldsEveryCommittedSampleEventsMetaAndTiming) {
  const memsnav::test::ScratchDir d("record-cli-sim");
  const auto db = d / "run.db";
  const auto r = run_memsnav("record --source sim:stationary --fast --duration 30 --out '" + db.string() + "'",
                             Streams::separate);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto c = committed_lines(r.out);
  ASSERT_FALSE(c.empty()) << r.out;
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_GE(c[i], c[i - 1]);
  const auto s = memsnav::io::verify_run(db);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.samples, c.back());
  // 30 s of data at the test bed's 0.165 s: the frame at first + 30 s is not written.
  EXPECT_NEAR(static_cast<double>(s.samples), 30.0 / 0.165, 3.0);
  EXPECT_LT(static_cast<double>(s.last_t_ns - s.first_t_ns) * 1e-9, 30.0);
  EXPECT_NE(r.out.find("(complete; stopped: duration)"), std::string::npos) << r.out;
  EXPECT_FALSE(line_starting(r.out, "Timing: ").empty()) << r.out;
  EXPECT_FALSE(line_starting(r.out, "Final position: ").empty()) << r.out;
  // Tethered, stdout not a terminal: state lines on stderr.
  EXPECT_NE(r.err.find("[gathering] LED blue blinking"), std::string::npos) << r.err;

  std::vector<std::string> kinds;
  for (const auto& e : memsnav::io::read_run_events(db)) kinds.push_back(e.kind);
  for (const char* k : {"start", "state", "calibration", "position", "stop", "result"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), k), kinds.end()) << k;
  const auto meta_of = [&](const std::string& key) {
    for (const auto& [k, v] : s.meta)
      if (k == key) return v;
    return std::string();
  };
  EXPECT_EQ(meta_of("source_spec"), "sim:stationary");
  EXPECT_EQ(meta_of("pacing"), "fast");
  EXPECT_EQ(meta_of("record_mode"), "tethered");
  EXPECT_NE(meta_of("software_version").find("memsnav "), std::string::npos);  // written by the store
  EXPECT_EQ(nlohmann::json::parse(meta_of("channel_units"))["gyro_z_counts"], "counts");
  EXPECT_FALSE(meta_of("calibration").empty());
  ASSERT_FALSE(s.timing_json.empty());
  const auto t = nlohmann::json::parse(s.timing_json);
  EXPECT_EQ(t["frames"].get<std::uint64_t>(), s.samples);
  EXPECT_NEAR(t["interval_s"]["mean"].get<double>(), 0.165, 0.01);
  EXPECT_GT(t["interval_s"]["std"].get<double>(), 0.0);  // the simulated clock jitters like the report's
}

// The reason a recording ended, as the run stores it: the `stop` event's reason and the reason of the
// run flow's transition out of gathering (kind "state"). {stop reason, transition event, its reason}.
struct StoredStop {
  std::string stop_reason, transition_event, transition_reason;
};
StoredStop stored_stop(const fs::path& db) {
  StoredStop out;
  for (const auto& e : memsnav::io::read_run_events(db)) {
    const auto d = nlohmann::json::parse(e.detail_json);
    if (e.kind == "stop") out.stop_reason = d.value("reason", "");
    if (e.kind == "state" && d.value("from", "") != "processing" &&
        (d.value("to", "") == "processing" || d.value("to", "") == "failed")) {
      out.transition_event = d.value("event", "");
      out.transition_reason = d.value("reason", "");
    }
  }
  return out;
}

TEST(RecordCli, StopReasonOfDurationEndOfSourceAndConsoleIsStoredNotStopButton) {
  const memsnav::test::ScratchDir d("record-cli-stop-reason");
  const auto dur = run_memsnav("record --source sim:stationary --fast --duration 30 --out '" + (d / "dur.db").string() + "'");
  ASSERT_EQ(dur.rc, 0) << dur.out;
  const auto a = stored_stop(d / "dur.db");
  EXPECT_EQ(a.stop_reason, "duration");
  EXPECT_EQ(a.transition_event, "stop");
  EXPECT_EQ(a.transition_reason, "duration");

  const auto end = run_memsnav("record --fast --source csv:'" + bundled_csv() + "' --out '" + (d / "end.db").string() + "'");
  ASSERT_EQ(end.rc, 0) << end.out;
  const auto b = stored_stop(d / "end.db");
  EXPECT_EQ(b.stop_reason, "end of source");
  EXPECT_EQ(b.transition_event, "source_exhausted");
  EXPECT_EQ(b.transition_reason, "end of source");

  // The console panel: Start, then Stop at once (during the first calibration: nothing gathered).
  std::ofstream(d / "keys") << "sx";
  const auto con = run_memsnav("record --fast --controls console --source sim:stationary --out '" + (d / "con.db").string() + "'",
                               {Streams::merged, "", (d / "keys").string()});
  ASSERT_EQ(con.rc, 0) << con.out;
  const auto c = stored_stop(d / "con.db");
  EXPECT_EQ(c.stop_reason, "stop button");
  EXPECT_EQ(c.transition_event, "stop");
  EXPECT_NE(c.transition_reason.find("stop button"), std::string::npos) << c.transition_reason;
}

TEST(RecordCli, StandaloneProcessesAtStopLikeRun) {
  const memsnav::test::ScratchDir d("record-cli-standalone");
  const auto rec = run_memsnav("record --mode standalone --source csv:'" + bundled_csv() + "' --out '" +
                                   (d / "run.db").string() + "'",
                               Streams::separate);
  ASSERT_EQ(rec.rc, 0) << rec.out << rec.err;
  EXPECT_EQ(rec.err, "");  // standalone: nothing live
  const auto run = run_memsnav("run --mode standalone --out '" + (d / "folder").string() + "'", Streams::separate);
  ASSERT_EQ(run.rc, 0) << run.err;
  const std::string want = line_starting(run.out, "Final position: ");
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(line_starting(rec.out, "Final position: "), want);
  EXPECT_EQ(memsnav::io::verify_run(d / "run.db").samples, 220U);
}

TEST(RecordCli, ReplayIsPacedAtTheRecordingsTimeStampsUnlessFast) {
  const memsnav::test::ScratchDir d("record-cli-replay");
  const auto t0 = std::chrono::steady_clock::now();
  const auto paced = run_memsnav("record --method none --duration 1.5 --source replay:'" + bundled_csv() + "' --out '" +
                                 (d / "paced.db").string() + "'");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(paced.rc, 0) << paced.out;
  const auto s = memsnav::io::verify_run(d / "paced.db");
  const double span = static_cast<double>(s.last_t_ns - s.first_t_ns) * 1e-9;
  EXPECT_GT(span, 1.3);
  EXPECT_GE(wall, span * 0.95);  // real time: not faster than the data
  // A transaction closes once it spans 100 ms of data: at 0.165 s per frame, two frames each.
  const auto c = committed_lines(paced.out);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.back(), s.samples);
  EXPECT_GE(c.size(), s.samples / 2);

  const auto fast = run_memsnav("record --fast --method none --source replay:'" + bundled_csv() + "' --out '" +
                                (d / "fast.db").string() + "'");
  ASSERT_EQ(fast.rc, 0) << fast.out;
  EXPECT_EQ(memsnav::io::verify_run(d / "fast.db").samples, 220U);
}

TEST(RecordCli, ErrorsNameTheOptionOrTheSource) {
  const memsnav::test::ScratchDir d("record-cli-errors");
  const auto db = d / "run.db";
  const auto ok = run_memsnav("record --fast --duration 2 --source sim:stationary --out '" + db.string() + "'");
  ASSERT_EQ(ok.rc, 0) << ok.out;
  const auto before = memsnav::io::verify_run(db).samples;

  const auto exists = run_memsnav("record --fast --source sim:stationary --out '" + db.string() + "'");
  EXPECT_EQ(exists.rc, 64) << exists.out;
  EXPECT_NE(exists.out.find("--out"), std::string::npos) << exists.out;
  EXPECT_NE(exists.out.find("exists"), std::string::npos) << exists.out;
  EXPECT_EQ(memsnav::io::verify_run(db).samples, before);  // untouched

  const auto missing = run_memsnav("record --source csv:/no/such/file.csv --out '" + (d / "m.db").string() + "'");
  EXPECT_EQ(missing.rc, 2) << missing.out;
  EXPECT_NE(missing.out.find("/no/such/file.csv"), std::string::npos) << missing.out;
  EXPECT_FALSE(fs::exists(d / "m.db"));

  const auto scheme = run_memsnav("record --source nosuch:x --out '" + (d / "s.db").string() + "'");
  EXPECT_EQ(scheme.rc, 2) << scheme.out;
  EXPECT_NE(scheme.out.find("unknown source scheme"), std::string::npos) << scheme.out;

  const auto method = run_memsnav("record --method nosuch --source sim:stationary --out '" + (d / "n.db").string() + "'");
  EXPECT_EQ(method.rc, 64) << method.out;
  EXPECT_NE(method.out.find("--method"), std::string::npos) << method.out;

  const auto no_dir = run_memsnav("record --source sim:stationary --out /no/such/dir/run.db");
  EXPECT_EQ(no_dir.rc, 64) << no_dir.out;

  const auto mode = run_memsnav("record --mode both --source sim:stationary --out '" + (d / "x.db").string() + "'");
  EXPECT_EQ(mode.rc, 64) << mode.out;
}

TEST(RecordCli, SourceWithoutNavigatorChannelsIsStillRecorded) {
  const memsnav::test::ScratchDir d("record-cli-nonav");
  const fs::path csv = d / "g.csv";
  {
    std::ofstream f(csv);
    f << "t_s,acc_x_g,gyro_z_dps\n";
    for (int i = 0; i < 50; ++i) f << i * 0.01 << ",0.01,0.5\n";
  }
  const auto r = run_memsnav("record --source csv:'" + csv.string() + "' --out '" + (d / "g.db").string() + "'",
                             Streams::separate);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("navigator off"), std::string::npos) << r.err;
  EXPECT_EQ(memsnav::io::verify_run(d / "g.db").samples, 50U);
}
