// `memsnav verify` and `memsnav export`, and a run database accepted by the reading commands (process,
// allan) with the same results as the recording it was made from.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "memsnav/app/run_store_jobs.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/io/sources.hpp"
#include "scratch.hpp"

namespace memsnav {
namespace {

namespace fs = std::filesystem;
using test::run_memsnav;

const fs::path kSample = fs::path(MEMSNAV_SOURCE_DIR) / "data/sample-run.csv";

const fs::path& tmp() {
  static const test::ScratchDir dir("verify-export");
  return dir.path();
}

// The sample recording copied into a run (through open_source and make_sink, as `record` does).
fs::path sample_run(const std::string& name, bool close = true) {
  const fs::path p = tmp() / name;
  if (fs::exists(p)) return p;
  auto src = io::open_source(kSample.string());
  auto sink = io::make_sink(p.string(), io::SinkOptions{10});
  sink->open(src->layout(), src->info());
  Frame f;
  while (src->next(f)) sink->write(f);
  if (close) sink->close();
  else sink->abort();  // a run store keeps the samples and stays incomplete
  return p;
}

std::vector<Frame> frames_of(const std::string& spec) {
  auto src = io::open_source(spec);
  std::vector<Frame> out;
  Frame f;
  while (src->next(f)) out.push_back(f);
  return out;
}

TEST(VerifyCli, JsonSummaryOfCompleteAndIncompleteRuns) {
  const auto n = frames_of(kSample.string()).size();
  auto r = run_memsnav("verify " + sample_run("a.db").string() + " --json", {test::Streams::stdout_only});
  ASSERT_EQ(r.rc, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["samples"].get<std::size_t>(), n);
  EXPECT_EQ(j["meta"]["profile"], "testbed-2007");

  r = run_memsnav("verify " + sample_run("b.db", false).string() + " --json", {test::Streams::stdout_only});
  ASSERT_EQ(r.rc, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["samples"].get<std::size_t>(), n);

  r = run_memsnav("verify " + sample_run("a.db").string(), {});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("samples: " + std::to_string(n)), std::string::npos) << r.out;
}

TEST(VerifyCli, DamagedOrForeignFilesExitTwo) {
  const fs::path garbage = tmp() / "garbage.db";
  std::ofstream(garbage) << "this is not a database at all, only text that is long enough";
  auto r = run_memsnav("verify " + garbage.string() + " --json", {test::Streams::stdout_only});
  EXPECT_EQ(r.rc, 2);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_FALSE(j["problem"].get<std::string>().empty());

  const fs::path copy = tmp() / "half.db";
  fs::copy_file(sample_run("a.db"), copy, fs::copy_options::overwrite_existing);
  fs::resize_file(copy, 4096);  // the first page only
  r = run_memsnav("verify " + copy.string(), {});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("NOT OK"), std::string::npos) << r.out;

  r = run_memsnav("verify " + (tmp() / "missing.db").string(), {});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("no such run file"), std::string::npos) << r.out;
}

TEST(ExportCli, CsvRoundTripsAndLegacyMatchesTheCsvPipeline) {
  const auto run = sample_run("a.db");
  const fs::path csv = tmp() / "exported.csv";
  fs::remove(csv);
  auto r = run_memsnav("export " + run.string() + " --format csv --out " + csv.string(), {});
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto a = frames_of(kSample.string()), b = frames_of(csv.string());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t_ns, b[i].t_ns) << i;
    for (std::size_t c = 0; c < 3; ++c) ASSERT_EQ(a[i].value[c], b[i].value[c]) << i;
  }
  const fs::path legacy = tmp() / "legacy";
  fs::remove_all(legacy);
  r = run_memsnav("export " + run.string() + " --format legacy --out " + legacy.string(), {});
  ASSERT_EQ(r.rc, 0) << r.out;
  for (const char* f : {"timing.txt", "accelx.txt", "accely.txt", "gyro.txt"}) EXPECT_TRUE(fs::exists(legacy / f)) << f;
}

TEST(ExportCli, LegacyNeedsTheCountsChannelsAndBadRequestsNameOptions) {
  const fs::path si = tmp() / "si.db";
  if (!fs::exists(si)) {
    io::RunStoreWriter w(si);
    Layout l;
    l.channels = {{"acc_x_mps2", Unit::mps2}, {"gyro_z_radps", Unit::radps}};
    w.open(l, RecordingInfo{});
    for (int i = 0; i < 10; ++i) {
      Frame f;
      f.t_ns = i * 10'000'000;
      f.value[0] = 0.1 * i;
      w.write(f);
    }
    w.close();
  }
  auto r = run_memsnav("export " + si.string() + " --format legacy --out " + (tmp() / "si-legacy").string(), {});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("acc_x_counts"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp() / "si-legacy"));
  r = run_memsnav("export " + si.string() + " --format yaml --out x", {});
  EXPECT_EQ(r.rc, 64) << r.out;
  // The job names the request field; the CLI names the option.
  app::ExportRunRequest q;
  q.file = si;
  q.format = "csv";
  try {
    (void)app::export_run(q);
    ADD_FAILURE() << "no RequestError";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "out");
  }
}

TEST(RunDbEverywhere, ProcessAndAllanGiveTheSameAnswersAsTheRecording) {
  const auto run = sample_run("a.db");
  auto strip = [](std::string s) {
    const auto p = s.find("\"file\"");  // allan names its input; everything else must agree
    return p == std::string::npos ? s : s.substr(0, p);
  };
  const auto p1 = run_memsnav("process " + kSample.string() + " --out " + (tmp() / "p1").string() + " --json",
                              {test::Streams::stdout_only});
  const auto p2 = run_memsnav("process " + run.string() + " --out " + (tmp() / "p2").string() + " --json",
                              {test::Streams::stdout_only});
  ASSERT_EQ(p1.rc, 0) << p1.out;
  ASSERT_EQ(p2.rc, 0) << p2.out;
  EXPECT_EQ(p1.out, p2.out);
  const auto p3 = run_memsnav("process rundb:" + run.string() + " --out " + (tmp() / "p3").string() + " --json",
                              {test::Streams::stdout_only});
  EXPECT_EQ(p1.out, p3.out);
  const auto a1 = run_memsnav("allan " + kSample.string() + " --channel gyro_z_counts --json", {test::Streams::stdout_only});
  const auto a2 = run_memsnav("allan " + run.string() + " --channel gyro_z_counts --json", {test::Streams::stdout_only});
  ASSERT_EQ(a1.rc, 0) << a1.out;
  ASSERT_EQ(a2.rc, 0) << a2.out;
  const auto j1 = nlohmann::json::parse(a1.out), j2 = nlohmann::json::parse(a2.out);
  EXPECT_EQ(j1["taus_s"].dump(), j2["taus_s"].dump());
  EXPECT_EQ(j1.dump().size() > 0, true);
  EXPECT_EQ(strip(j1.dump()), strip(j2.dump()));
}

}  // namespace
}  // namespace memsnav
