// app::execute_run / app::run_session: run folder contents, manifest, atomicity on failure, Stop/abort by interrupt,
// recalibration segments, start delay; LegacyFolderSource and the source factory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/app/run_session.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/csv_recording.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/legacy_source.hpp"
#include "memsnav/io/source_factory.hpp"
#include "scratch.hpp"
#include "cli_run.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  static const memsnav::test::ScratchDir root("run");
  const auto d = root / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using memsnav::test::sample_run_csv;

std::set<std::string> names_in(const fs::path& d) {
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator(d)) s.insert(e.path().filename().string());
  return s;
}

app::RunSessionOptions options(const fs::path& runs) {
  app::RunSessionOptions o;
  o.config.calibration_points = 50;
  o.runs_dir = runs;
  o.source_spec = "csv:" + sample_run_csv().string();
  o.testbed = "testbed-2007";
  o.version = "test";
  o.legacy_files = true;  // these tests read the report's files; run.db is written either way
  return o;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// The bundled recording with row `bad_row` (1-based over data rows) replaced by a row with an
// out-of-range count.
fs::path corrupted_copy(const fs::path& dir, std::size_t bad_row) {
  std::ifstream in(sample_run_csv());
  std::ostringstream out;
  std::string line;
  std::size_t row = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#' && header_seen) {
      if (++row == bad_row) {
        out << line.substr(0, line.find(',')) << ",2000,512,512\n";
        continue;
      }
    }
    if (!line.empty() && line[0] != '#') header_seen = true;
    out << line << "\n";
  }
  const auto p = dir / "corrupt.csv";
  std::ofstream(p) << out.str();
  return p;
}

}  // namespace

TEST(RunSession, BundledRunFolderHasEverythingAndReproduces) {
  const auto runs = fresh_dir("full");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  std::size_t progress_calls = 0;
  std::vector<run::State> states;
  app::RunSessionHooks h;
  h.progress = [&](const run::GatheredSample&) { ++progress_calls; };
  h.transition = [&](const run::Transition& t) { states.push_back(t.to); };
  const app::RunOutcome r = app::execute_run(src, o, h);
  // Exactly one finished folder, no partial.
  const auto entries = names_in(runs);
  ASSERT_EQ(entries.size(), 1U);
  EXPECT_EQ(entries.begin()->find(".partial"), std::string::npos);
  EXPECT_EQ(r.folder, runs / *entries.begin());
  const std::set<std::string> expected{"raw.csv",       "timing.txt",    "accelx.txt",    "accely.txt",
                                       "gyro.txt",      "cal.txt",       "accelxcal.txt", "accelycal.txt",
                                       "gyrocal.txt",   "positionx.txt", "positiony.txt", "positiong.txt",
                                       "xposition.txt", "yposition.txt", "run.json",      "run.db"};
  EXPECT_EQ(names_in(r.folder), expected);
  // 220 frames: 100 calibration + 120 gathered; progress every 10.
  EXPECT_EQ(r.position.samples, 120U);
  EXPECT_EQ(progress_calls, 12U);
  EXPECT_EQ(states.back(), run::State::Done);
  // Manifest fields.
  const auto m = read_json(r.folder / "run.json");
  EXPECT_EQ(m, r.manifest);
  EXPECT_EQ(m["format"], "memsnav-run");
  EXPECT_EQ(m["memsnav_version"], "test");
  EXPECT_EQ(m["testbed"], "testbed-2007");
  EXPECT_EQ(m["points"], 50);
  EXPECT_EQ(m["samples_gathered"], 120);
  EXPECT_EQ(m["frames"]["received"], 220);
  EXPECT_EQ(m["frames"]["stored_raw_csv"], 220);
  EXPECT_EQ(m["source"]["spec"], o.source_spec);
  EXPECT_EQ(m["source"]["profile"], "testbed-2007");
  ASSERT_EQ(m["calibrations"].size(), 1U);
  EXPECT_EQ(m["calibrations"][0]["points"], 50);
  EXPECT_DOUBLE_EQ(m["result"]["x_m"].get<double>(), r.position.x_m);
  EXPECT_TRUE(m["legacy_processing"]["matches_streaming"].get<bool>());
  std::vector<std::string> to;
  for (const auto& e : m["state_log"]) to.push_back(e["to"]);
  EXPECT_EQ(to, (std::vector<std::string>{"communicating", "calibrating_gyro", "calibrating_accelerometers",
                                          "gathering", "processing", "done"}));
  EXPECT_EQ(m["state_log"][3]["led"]["blue"], "blinking");
  EXPECT_EQ(m["state_log"][2]["led"]["yellow"], "blinking");
  EXPECT_EQ(m["state_log"][1]["led"]["blue"], "on");
  // The gathering starts at frame 100 (t = 100 * 0.165 s); the log carries data times.
  EXPECT_NEAR(m["state_log"][3]["t_s"].get<double>(), 99 * 0.165, 1e-9);
  // cal.txt holds the first calibration's biases.
  const auto bias = io::read_cal_file(r.folder / "cal.txt");
  EXPECT_DOUBLE_EQ(bias.acc_x_V, m["calibrations"][0]["acc_x_bias_V"].get<double>());
  EXPECT_DOUBLE_EQ(bias.gyro_V, m["calibrations"][0]["gyro_bias_V"].get<double>());
  // The stored legacy folder alone reproduces the final position with `memsnav process`'s code.
  io::LegacyProcessOptions po;
  po.write_intermediates = false;
  const auto lr = io::process_legacy_folder(r.folder, r.folder, po);
  EXPECT_NEAR(lr.x_m, r.position.x_m, 1e-9);
  EXPECT_NEAR(lr.y_m, r.position.y_m, 1e-9);
  EXPECT_NEAR(lr.heading_deg, r.position.heading_deg, 1e-9);
  // Replaying raw.csv gives the identical result (it holds every frame from Start on).
  io::CsvRecordingSource again(r.folder / "raw.csv");
  const auto runs2 = fresh_dir("full-replay");
  const app::RunOutcome r2 = app::execute_run(again, options(runs2));
  EXPECT_EQ(r2.position.x_m, r.position.x_m);
  EXPECT_EQ(r2.position.y_m, r.position.y_m);
  EXPECT_EQ(r2.position.heading_deg, r.position.heading_deg);
  // Sanity against the generator's truth (4.0 m, 0.9 m, 89.1 deg): the report's algorithm drifts, but
  // heading comes from the gyro alone and is close; the position is within a metre.
  EXPECT_NEAR(r.position.heading_deg, 89.1, 1.5);
  EXPECT_NEAR(r.position.x_m, 4.0, 1.0);
  EXPECT_NEAR(r.position.y_m, 0.9, 1.0);
}

TEST(RunSession, SamplesLimitStopsGathering) {
  const auto runs = fresh_dir("limit");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  o.config.samples = 30;
  const auto r = app::execute_run(src, o);
  EXPECT_EQ(r.position.samples, 30U);
  EXPECT_EQ(r.manifest["state_log"][4]["event"], "target_reached");
  EXPECT_EQ(r.manifest["frames"]["received"], 130);
  std::ifstream t(r.folder / "timing.txt");
  std::size_t lines = 0;
  for (std::string l; std::getline(t, l);) ++lines;
  EXPECT_EQ(lines, 30U);
}

TEST(RunSession, SourceFailingMidRunLeavesNothing) {
  const auto runs = fresh_dir("fail");
  const auto dir = fresh_dir("fail-src");
  const auto bad = corrupted_copy(dir, 150);
  io::CsvRecordingSource src(bad);
  try {
    app::execute_run(src, options(runs));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad.string());
    EXPECT_EQ(e.field(), "acc_x_counts");
    EXPECT_EQ(e.line(), 7U + 150U);  // 6 metadata lines + header on line 7, then rows
  }
  EXPECT_TRUE(names_in(runs).empty());  // no folder, no .partial
}

TEST(RunSession, SourceTooShortToCalibrateLeavesNothing) {
  const auto runs = fresh_dir("short");
  const auto dir = fresh_dir("short-src");
  std::ifstream in(sample_run_csv());
  std::ofstream out(dir / "short.csv");
  std::string line;
  for (int i = 0; i < 6 + 1 + 70 && std::getline(in, line); ++i) out << line << "\n";
  out.close();
  io::CsvRecordingSource src(dir / "short.csv");
  try {
    app::execute_run(src, options(runs));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("accelerometer calibration after 20 of 50"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(names_in(runs).empty());
}

TEST(RunSession, ExplicitOutFolderAndRefusalToOverwrite) {
  const auto base = fresh_dir("out");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(base / "unused");
  o.out = base / "myrun";
  const auto r = app::execute_run(src, o);
  EXPECT_EQ(r.folder, base / "myrun");
  EXPECT_TRUE(fs::exists(base / "myrun" / "run.json"));
  EXPECT_FALSE(fs::exists(base / "myrun.partial"));
  io::CsvRecordingSource src2(sample_run_csv());
  try {
    app::execute_run(src2, o);  // not empty any more
    FAIL() << "expected RequestError";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "out");  // the request field, not a command-line option
  }
  EXPECT_TRUE(fs::exists(base / "myrun" / "run.json"));  // untouched
}

TEST(RunSession, PlanarMethodStoresItsTrackAndReproducesIt) {
  const auto runs = fresh_dir("planar");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  o.config.method = "planar";
  const auto r = app::execute_run(src, o);
  const auto m = read_json(r.folder / "run.json");
  EXPECT_EQ(m["method"], "planar");
  EXPECT_EQ(m["legacy_processing"]["method"], "planar");
  EXPECT_TRUE(m["legacy_processing"]["matches_streaming"].get<bool>());
  EXPECT_TRUE(fs::exists(r.folder / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(r.folder / "xposition.txt"));
  EXPECT_EQ(r.position.samples, 120U);
  // A different integrator from the legacy one on the same data (the legacy result is X = 4.4598 m).
  io::CsvRecordingSource src2(sample_run_csv());
  const auto legacy = app::execute_run(src2, options(fresh_dir("planar-legacy")));
  EXPECT_GT(std::fabs(r.position.x_m - legacy.position.x_m), 1e-3);
  EXPECT_DOUBLE_EQ(std::round(r.position.heading_deg), std::round(legacy.position.heading_deg));
  // The track's last row is the final position.
  std::ifstream in(r.folder / "trajectory.csv");
  std::string line, last;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,x_m,y_m,z_m,yaw_deg");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, 120U);
  std::stringstream ss(last);
  std::string cell;
  std::vector<double> v;
  while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 5U);
  EXPECT_DOUBLE_EQ(v[1], r.position.x_m);
  EXPECT_DOUBLE_EQ(v[2], r.position.y_m);
}

// A device-like source: the bundled recording, then nothing but timeouts (a blocked device read).
class StallingSource : public Source {
 public:
  StallingSource() : inner_(sample_run_csv()) {}
  const Layout& layout() const override { return inner_.layout(); }
  const RecordingInfo& info() const override { return inner_.info(); }
  bool next(Frame& out) override { return inner_.next(out); }
  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override {
    if (!done_ && inner_.next(out)) return PollStatus::frame;
    done_ = true;
    ++timeouts_;
    last_timeout_ = timeout;
    return PollStatus::timeout;
  }
  int timeouts_ = 0;
  std::chrono::nanoseconds last_timeout_{0};

 private:
  io::CsvRecordingSource inner_;
  bool done_ = false;
};

TEST(RunSession, CtrlCIsNoticedWhileTheSourceTimesOut) {
  const auto runs = fresh_dir("stall");
  StallingSource src;
  app::RunSessionHooks h;
  h.interrupts = [&] { return src.timeouts_ >= 3 ? 1 : 0; };  // Ctrl-C pressed during the stall
  const auto r = app::execute_run(src, options(runs), h);
  EXPECT_EQ(src.timeouts_, 3);
  EXPECT_GT(src.last_timeout_.count(), 0);
  EXPECT_LE(src.last_timeout_, std::chrono::nanoseconds(std::chrono::milliseconds(200)));
  EXPECT_EQ(r.position.samples, 120U);  // Stop processes everything gathered
  EXPECT_EQ(r.manifest["state_log"].back()["event"], "processing_done");
  EXPECT_EQ(r.manifest["source"]["stats"]["frames"], 0);  // the fake does not stamp frames
}

TEST(RunSession, UnknownMethodNamesTheRequestField) {
  const auto runs = fresh_dir("nosuch");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  o.config.method = "nosuch";
  try {
    app::execute_run(src, o);
    FAIL() << "expected RequestError";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "method");
    EXPECT_NE(std::string(e.what()).find("legacy, planar"), std::string::npos);
  }
  EXPECT_TRUE(names_in(runs).empty());
}

TEST(RunSession, FirstInterruptStopsSecondAborts) {
  const auto runs = fresh_dir("sigint");
  {
    io::CsvRecordingSource src(sample_run_csv());
    int calls = 0;
    app::RunSessionHooks h;
    h.interrupts = [&] { return ++calls > 140 ? 1 : 0; };  // Ctrl-C after 140 frames
    const auto r = app::execute_run(src, options(runs), h);
    EXPECT_EQ(r.position.samples, 40U);
    EXPECT_EQ(r.manifest["state_log"][4]["event"], "stop");
  }
  const auto runs2 = fresh_dir("sigint2");
  io::CsvRecordingSource src(sample_run_csv());
  int calls = 0;
  app::RunSessionHooks h;
  h.interrupts = [&] {
    ++calls;
    return calls > 150 ? 2 : 0;
  };
  EXPECT_THROW(app::execute_run(src, options(runs2), h), app::RunAborted);
  EXPECT_TRUE(names_in(runs2).empty());
  // Ctrl-C during the first calibration: nothing to process, nothing stored.
  const auto runs3 = fresh_dir("sigint3");
  io::CsvRecordingSource src3(sample_run_csv());
  calls = 0;
  h.interrupts = [&] { return ++calls > 30 ? 1 : 0; };
  EXPECT_THROW(app::execute_run(src3, options(runs3), h), app::RunAborted);
  EXPECT_TRUE(names_in(runs3).empty());
}

TEST(RunSession, RecalibrationWritesSegmentsThatReproduceTheComposedResult) {
  const auto runs = fresh_dir("recal");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  o.config.calibration_points = 5;
  o.recalibrate_every = 40;
  const auto r = app::execute_run(src, o);
  const auto& segs = r.manifest["segments"];
  ASSERT_GE(segs.size(), 3U);
  const auto files = names_in(r.folder);
  EXPECT_TRUE(files.count("segment-1"));
  EXPECT_TRUE(files.count("segment-2"));
  EXPECT_FALSE(files.count("xposition.txt"));  // one bias cannot describe a recalibrated run
  EXPECT_TRUE(r.manifest["legacy_processing"]["matches_streaming"].get<bool>());
  EXPECT_EQ(r.manifest["calibrations"].size(), segs.size());
  // Segment 2's own legacy folder, processed alone, gives its local result.
  const auto lr = io::process_legacy_folder(r.folder / "segment-2", r.folder / "segment-2", io::LegacyProcessOptions{});
  EXPECT_NEAR(lr.x_m, segs[1]["local"]["x_m"].get<double>(), 1e-9);
  EXPECT_EQ(lr.samples, segs[1]["samples"].get<std::size_t>());
  // 220 frames = 10 + 40 + 10 + 40 + 10 + 40 + 10 + 40 + 10 + 10: samples = 170.
  EXPECT_EQ(r.position.samples, 170U);
}

TEST(RunSession, StartDelayDropsFramesInTheCommunicatingState) {
  const auto runs = fresh_dir("delay");
  io::CsvRecordingSource src(sample_run_csv());
  auto o = options(runs);
  o.start_delay_s = 0.9;  // 0, 0.165, ..., 0.825 dropped (6 frames), Start at 0.99 s
  const auto r = app::execute_run(src, o);
  EXPECT_EQ(r.manifest["frames"]["before_start"], 6);
  EXPECT_EQ(r.manifest["frames"]["stored_raw_csv"], 214);
  EXPECT_EQ(r.position.samples, 114U);
  EXPECT_EQ(r.manifest["state_log"][1]["to"], "calibrating_gyro");
}

TEST(LegacySource, ReplaysAFolderAndReportsBadCounts) {
  const auto d = fresh_dir("legacy");
  {
    io::LegacyFolderWriter w(d);
    for (int i = 0; i < 5; ++i) w.push(i * 165'000'000LL, 500 + i, 510, i == 4 ? 1023 : 512);
    w.set_bias(legacy::Bias{2.5, 2.5, 2.5});
    w.close();
  }
  io::SourceOptions so;
  for (const std::string& spec : {"legacy:" + d.string(), d.string()}) {
    auto src = io::open_source(spec, so);
    ASSERT_EQ(src->layout().size(), 3U);
    EXPECT_EQ(src->layout().channels[2].name, "gyro_z_counts");
    Frame f;
    int n = 0;
    while (src->next(f)) {
      EXPECT_EQ(f.t_ns, n * 165'000'000LL);
      EXPECT_EQ(f.value[0], 500 + n);
      ++n;
    }
    EXPECT_EQ(n, 5);
    EXPECT_TRUE(f.is_saturated(2));
  }
  io::LegacyFolderSource direct(d);
  ASSERT_TRUE(direct.cal_bias().has_value());
  EXPECT_DOUBLE_EQ(direct.cal_bias()->gyro_V, 2.5);
  // A count beyond 10 bits: error names accelx.txt, the line and the field.
  std::ofstream(d / "accelx.txt") << "500\n501\n5000\n503\n504\n";
  io::LegacyFolderSource bad(d);
  Frame f;
  try {
    while (bad.next(f)) {
    }
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("accelx.txt"), std::string::npos);
    EXPECT_EQ(e.line(), 3U);
    EXPECT_EQ(e.field(), "acc_x_counts");
  }
  EXPECT_THROW(io::LegacyFolderSource(d / "nope"), InputError);
}

TEST(LegacySource, RunOnALegacyFolder) {
  // A run folder's legacy files are themselves a legacy recording: replay them as a source.
  const auto runs = fresh_dir("legacy-run-a");
  io::CsvRecordingSource src(sample_run_csv());
  const auto first = app::execute_run(src, options(runs));
  auto leg = io::open_source("legacy:" + first.folder.string(), io::SourceOptions{});
  auto o = options(fresh_dir("legacy-run-b"));
  o.config.calibration_points = 5;
  const auto r = app::execute_run(*leg, o);
  EXPECT_EQ(r.position.samples, 110U);  // 120 - 2 x 5
  EXPECT_TRUE(std::isfinite(r.position.x_m));
}

TEST(SourceFactory, SchemesPathsAndRegistration) {
  io::SourceOptions so;
  so.seed = 77;
  auto csv = io::open_source(sample_run_csv().string(), so);  // bare file -> csv
  EXPECT_NE(dynamic_cast<io::CsvRecordingSource*>(csv.get()), nullptr);
  auto csv2 = io::open_source("csv:" + sample_run_csv().string(), so);
  EXPECT_NE(dynamic_cast<io::CsvRecordingSource*>(csv2.get()), nullptr);
  try {
    io::open_source("nosuch:thing", so);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown source scheme 'nosuch:'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("csv:"), std::string::npos);
  }
  EXPECT_THROW(io::open_source("/no/such/file.csv", so), InputError);
  EXPECT_THROW(io::open_source("csv:", so), InputError);
  // Extension point (the simulator registers "sim" the same way).
  std::string got_rest;
  std::uint64_t got_seed = 0;
  io::register_source_scheme("fake-test", [&](const std::string& rest, const io::SourceOptions& o) {
    got_rest = rest;
    got_seed = o.seed;
    return std::unique_ptr<Source>(std::make_unique<io::CsvRecordingSource>(sample_run_csv()));
  });
  auto fake = io::open_source("fake-test:stationary", so);
  EXPECT_EQ(got_rest, "stationary");
  EXPECT_EQ(got_seed, 77U);
  const auto schemes = io::source_schemes();
  EXPECT_NE(std::find(schemes.begin(), schemes.end(), "fake-test"), schemes.end());
  EXPECT_NE(std::find(schemes.begin(), schemes.end(), "legacy"), schemes.end());
  EXPECT_THROW(io::register_source_scheme("x", {}), std::invalid_argument);
  EXPECT_THROW(io::register_source_scheme("Bad Name", [](const std::string&, const io::SourceOptions&) {
                 return std::unique_ptr<Source>();
               }),
               std::invalid_argument);
}
