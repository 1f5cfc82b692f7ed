// The run store: round trip (exact values, seq, saturation), bounded transactions, the incomplete flag,
// metadata/events/timing, reading through open_source, verify_run on damaged files, an old-schema
// fixture. Full disk and kill -9 are in test_run_store_faults.cpp.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "io_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {
namespace {

namespace fs = std::filesystem;
using test::io_tmp_dir;

template <class F>
void expect_input_error(F&& f, const std::string& needle) {
  const InputError e = test::catch_input(f);
  EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
}

fs::path fresh(const std::string& name) { return test::fresh_run_path("runstore", name); }
using test::six_counts;

Frame counts_frame(std::uint64_t i, std::int64_t dt_ns = 100'000) {
  Frame f;
  f.t_ns = static_cast<std::int64_t>(i) * dt_ns + 5;
  f.seq = i;
  for (std::size_t c = 0; c < 6; ++c) f.value[c] = static_cast<double>((i * 7 + c * 131) % 1024);
  f.saturated = (f.value[0] == 0.0 || f.value[0] == 1023.0) ? 1U : 0U;
  return f;
}

RunStoreOptions with_bits(int bits) {
  RunStoreOptions o;
  o.adc_bits = bits;
  return o;
}

RecordingInfo info() {
  RecordingInfo i;
  i.profile = "testbed-2007";
  i.rate_hz = 10000.0;
  i.device = "sim:test";
  i.extra = {{"operator", "unit 7"}};
  return i;
}

std::vector<Frame> read_all(const std::string& spec, Layout* layout = nullptr) {
  auto src = open_source(spec);
  if (layout) *layout = src->layout();
  std::vector<Frame> out;
  Frame f;
  while (src->next(f)) out.push_back(f);
  return out;
}

TEST(RunStore, RoundTripIsExactForCountsAndArbitraryDoubles) {
  const auto p = fresh("exact.db");
  Layout l;
  l.channels = {{"acc_x_mps2", Unit::mps2}, {"gyro_z_radps", Unit::radps}, {"n_counts", Unit::counts}};
  std::vector<Frame> in;
  const double odd[] = {0.1, -1e-300, 1.7976931348623157e308, -0.0, 123456789012345678.0, 3.0, -2.5, 4.9e-324};
  for (std::size_t i = 0; i < std::size(odd); ++i) {
    Frame f;
    f.t_ns = -1000 + static_cast<std::int64_t>(i) * 1'000'000'000'000LL;  // negative and large times
    f.seq = 1000 + i * 3;
    f.value[0] = odd[i];
    f.value[1] = -odd[std::size(odd) - 1 - i];
    f.value[2] = static_cast<double>(i);
    f.saturated = static_cast<std::uint32_t>(i % 2 ? 0x5U : 0U);
    in.push_back(f);
  }
  {
    RunStoreWriter w(p);
    w.open(l, info());
    for (const auto& f : in) w.write(f);
    w.close();
  }
  Layout back;
  const auto out = read_all("rundb:" + p.string(), &back);
  ASSERT_EQ(back.size(), 3U);
  EXPECT_EQ(back.channels[0].name, "acc_x_mps2");
  EXPECT_EQ(back.channels[1].unit, Unit::radps);
  EXPECT_EQ(back.channels[2].unit, Unit::counts);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].t_ns, in[i].t_ns);
    EXPECT_EQ(out[i].seq, in[i].seq);
    EXPECT_EQ(out[i].saturated, in[i].saturated);
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_EQ(std::signbit(out[i].value[c]), std::signbit(in[i].value[c])) << i << " " << c;
      EXPECT_EQ(out[i].value[c], in[i].value[c]) << i << " " << c;
    }
  }
}

TEST(RunStore, SummaryMetaEventsTimingAndCompleteFlag) {
  const auto p = fresh("meta.db");
  std::vector<std::uint64_t> commits;
  RunStoreOptions o;
  o.on_commit = [&](std::uint64_t n) { commits.push_back(n); };
  o.adc_bits = 10;
  RunStoreWriter w(p, o);
  w.set_meta("calibration", "before-open.yaml");
  w.open(six_counts(), info());
  w.add_event({5, "start", "{}"});
  for (std::uint64_t i = 0; i < 2500; ++i) w.write(counts_frame(i));  // 0.25 s at 10 kHz
  w.add_event({249'900'005, "stop", R"({"why":"test"})"});
  w.set_timing(R"({"rate_hz":10000})");
  EXPECT_EQ(w.frames(), 2500U);
  const auto before_close = verify_run(p);  // a second connection sees what is committed so far
  EXPECT_TRUE(before_close.ok) << before_close.problem;
  EXPECT_FALSE(before_close.complete);
  EXPECT_EQ(before_close.samples, w.committed());
  w.close();
  const auto s = verify_run(p);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.samples, 2500U);
  EXPECT_EQ(s.schema_version, 1);
  EXPECT_EQ(s.first_t_ns, 5);
  EXPECT_EQ(s.last_t_ns, 2499 * 100'000 + 5);
  EXPECT_EQ(s.events, 2U);
  EXPECT_EQ(s.timing_json, R"({"rate_hz":10000})");
  auto has = [&](const std::string& k, const std::string& v) {
    for (const auto& [mk, mv] : s.meta)
      if (mk == k) return mv == v;
    return false;
  };
  EXPECT_TRUE(has("calibration", "before-open.yaml"));
  EXPECT_TRUE(has("operator", "unit 7"));
  EXPECT_TRUE(has("adc_bits", "10"));
  EXPECT_TRUE(has("profile", "testbed-2007"));
  EXPECT_TRUE(has("schema_version", "1"));
  // Bounded transactions: 100 ms of data at 10 kHz = 1000 frames per commit, totals increasing.
  ASSERT_GE(commits.size(), 3U);
  EXPECT_EQ(commits.front(), 1001U);  // the commit comes with the frame that reaches 100 ms
  for (std::size_t i = 1; i < commits.size(); ++i) {
    EXPECT_GT(commits[i], commits[i - 1]);
    EXPECT_LE(commits[i] - commits[i - 1], 1001U);
  }
  EXPECT_EQ(commits.back(), 2500U);
  const auto ev = read_run_events(p);
  ASSERT_EQ(ev.size(), 2U);
  EXPECT_EQ(ev[0].kind, "start");
  EXPECT_EQ(ev[1].detail_json, R"({"why":"test"})");
  // A finished run is one self-contained file.
  EXPECT_FALSE(fs::exists(p.string() + "-wal"));
}

TEST(RunStore, FrameLimitBoundsTheTransaction) {
  const auto p = fresh("frames.db");
  RunStoreOptions o;
  o.max_in_flight_frames = 64;
  o.max_in_flight_ns = std::numeric_limits<std::int64_t>::max();
  std::vector<std::uint64_t> commits;
  o.on_commit = [&](std::uint64_t n) { commits.push_back(n); };
  RunStoreWriter w(p, o);
  w.open(six_counts(), info());
  for (std::uint64_t i = 0; i < 200; ++i) w.write(counts_frame(i));
  EXPECT_EQ(w.committed(), 192U);
  EXPECT_EQ(w.flush(), 200U);
  w.close();
  EXPECT_EQ(commits, (std::vector<std::uint64_t>{64, 128, 192, 200, 200}));
}

TEST(RunStore, DestructionWithoutCloseKeepsDataAndLeavesRunIncomplete) {
  const auto p = fresh("abandoned.db");
  {
    RunStoreWriter w(p);
    w.open(six_counts(), info());
    for (std::uint64_t i = 0; i < 1500; ++i) w.write(counts_frame(i));
  }
  const auto s = verify_run(p);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.samples, 1500U);  // even the frames of the open transaction were committed
  const auto out = read_all(p.string());  // bare path: detected by its SQLite header
  ASSERT_EQ(out.size(), 1500U);
  EXPECT_EQ(out[1499].value[3], counts_frame(1499).value[3]);
}

TEST(RunStore, RefusesExistingFileAndBadFrames) {
  const auto p = fresh("exists.db");
  std::ofstream(p) << "x";
  RunStoreWriter w(p);
  expect_input_error([&] { w.open(six_counts(), info()); }, "already exists");
  const auto q = fresh("bad-frames.db");
  RunStoreOptions o;
  o.adc_bits = 10;
  RunStoreWriter v(q, o);
  v.open(six_counts(), info());
  v.write(counts_frame(1));
  EXPECT_THROW(v.write(counts_frame(1)), std::invalid_argument);  // time does not increase
  Frame f = counts_frame(2);
  f.value[2] = 1024;  // out of a 10-bit range
  EXPECT_THROW(v.write(f), std::invalid_argument);
  f.value[2] = 3.5;
  EXPECT_THROW(v.write(f), std::invalid_argument);
  f.value[2] = std::nan("");
  EXPECT_THROW(v.write(f), std::invalid_argument);
  v.close();
  EXPECT_EQ(verify_run(q).samples, 1U);
  auto nameless = make_sink("rundb:");
  expect_input_error([&] { nameless->open(six_counts(), info()); }, "empty run file name");
}

TEST(RunStore, MakeSinkWritesRuns) {
  const auto p = fresh("sink.db");
  for (const std::string& spec : {"rundb:" + p.string(), p.string()}) {
    fs::remove(p);
    auto sink = make_sink(spec, SinkOptions{10});
    sink->open(six_counts(), info());
    for (std::uint64_t i = 0; i < 10; ++i) sink->write(counts_frame(i));
    sink->close();
    EXPECT_EQ(sink->path(), p);
    const auto s = verify_run(p);
    EXPECT_TRUE(s.ok && s.complete) << s.problem;
    EXPECT_EQ(s.samples, 10U);
  }
}

TEST(RunStore, SourceInfoAndStats) {
  const auto p = fresh("info.db");
  {
    RunStoreWriter w(p, with_bits(10));
    w.open(six_counts(), info());
    for (std::uint64_t i = 0; i < 100; ++i) {
      Frame f = counts_frame(i);
      if (i >= 50) f.seq += 3;  // three frames lost at the device
      w.write(f);
    }
    w.close();
  }
  auto src = open_source(p.string());
  EXPECT_EQ(src->info().profile, "testbed-2007");
  EXPECT_EQ(src->info().rate_hz, 10000.0);
  EXPECT_EQ(src->info().device, "sim:test");
  Frame f;
  std::size_t n = 0;
  while (src->next(f)) ++n;
  EXPECT_EQ(n, 100U);
  EXPECT_EQ(src->stats().sequence_gaps, 1U);
  EXPECT_EQ(src->stats().dropped_frames, 3U);
  EXPECT_EQ(src->position().line, 100U);
  // A 12-bit run read with the 10-bit test bed: refused like a CSV recording.
  const auto q = fresh("bits12.db");
  {
    RunStoreWriter w(q, with_bits(12));
    w.open(six_counts(), info());
    w.write(counts_frame(0));
    w.close();
  }
  expect_input_error([&] { (void)open_source("rundb:" + q.string()); }, "12 bits");
}

// --- damaged files: verify_run reports, never throws; readers give InputError -------------------------

fs::path good_run(const std::string& name, std::uint64_t frames) {
  const auto p = fresh(name);
  RunStoreWriter w(p);
  w.open(six_counts(), info());
  for (std::uint64_t i = 0; i < frames; ++i) w.write(counts_frame(i));
  w.close();
  return p;
}

TEST(RunStoreVerify, EmptyGarbageTruncatedAndNonRunFiles) {
  const auto empty = fresh("empty.db");
  std::ofstream(empty).flush();
  auto s = verify_run(empty);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.problem.find("empty"), std::string::npos) << s.problem;

  const auto garbage = fresh("garbage.db");
  std::ofstream(garbage) << "t_s,acc_x_counts\n0,1\n";
  s = verify_run(garbage);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.problem.find("SQLite"), std::string::npos) << s.problem;

  const auto p = good_run("truncated.db", 20000);
  fs::resize_file(p, fs::file_size(p) / 2);
  s = verify_run(p);
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.problem.empty());
  expect_input_error([&] { (void)read_all("rundb:" + p.string()); }, "truncated.db");

  const auto other = fresh("other.db");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t (x); INSERT INTO t VALUES (1);", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  s = verify_run(other);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.problem.find("not a memsnav run"), std::string::npos) << s.problem;
  expect_input_error([&] { (void)open_source(other.string()); }, "not a memsnav run");
  expect_input_error([&] { (void)verify_run(fresh("missing.db")); }, "no such run file");
}

TEST(RunStoreVerify, CorruptedPageIsFound) {
  const auto p = good_run("corrupt.db", 20000);
  const auto size = fs::file_size(p);
  ASSERT_GT(size, 8 * 4096U);
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2 / 4096 * 4096));  // a page in the middle of the samples
    const std::string junk(4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const auto s = verify_run(p);
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.problem.empty());
}

TEST(RunStoreVerify, CountMismatchIsFound) {
  const auto p = good_run("count.db", 100);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "DELETE FROM samples WHERE t_ns > 5000000", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const auto s = verify_run(p);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.problem.find("records 100 committed samples"), std::string::npos) << s.problem;
}

TEST(RunStoreSchema, VersionOneFixtureOpens) {
  // The v1 schema as text (tests/io/data/run_store_v1.sql): a newer memsnav must keep reading it.
  const auto p = fresh("fixture-v1.db");
  std::ifstream in(test::kSourceDir / "tests/io/data/run_store_v1.sql");
  ASSERT_TRUE(in) << "fixture missing";
  std::stringstream sql;
  sql << in.rdbuf();
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    ASSERT_EQ(sqlite3_exec(db, sql.str().c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
    sqlite3_close(db);
  }
  const auto s = verify_run(p);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.schema_version, 1);
  EXPECT_EQ(s.samples, 4U);
  EXPECT_EQ(s.events, 2U);
  Layout l;
  const auto f = read_all(p.string(), &l);
  ASSERT_EQ(l.size(), 3U);
  EXPECT_EQ(l.channels[2].name, "gyro_z_counts");
  ASSERT_EQ(f.size(), 4U);
  EXPECT_EQ(f[3].t_ns, 30'000'000);
  EXPECT_EQ(f[3].value[2], 515.0);
  EXPECT_EQ(f[1].value[0], 511.0);
  EXPECT_EQ(f[2].saturated, 2U);
  // A file claiming a newer schema is refused with a clear message.
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  EXPECT_NE(verify_run(p).problem.find("newer memsnav"), std::string::npos);
  expect_input_error([&] { (void)open_source(p.string()); }, "newer memsnav");
}

}  // namespace
}  // namespace memsnav::io
