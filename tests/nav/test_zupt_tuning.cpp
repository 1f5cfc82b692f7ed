// Detector "auto" (nav/zupt_tuning.hpp): the candidate grid, the refusal as a causal detector, the
// choice on real trials (the smallest residual, inside the grid, decades apart for running and
// shuffling), and the measured PyShoe figure through app::evaluate (docs/nav_ins.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "device_replay.hpp"
#include "memsnav/app/evaluate.hpp"
#include "memsnav/app/navigate.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/ins_navigator.hpp"
#include "memsnav/nav/zero_velocity.hpp"
#include "memsnav/nav/zupt_tuning.hpp"
#include "scratch.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {

const fs::path kTuningPyShoe = fs::path(MEMSNAV_SHARED_DATA_DIR) / "pyshoe-vicon";

std::vector<nav::ImuSample> tuning_samples(const fs::path& file) {
  const std::string spec = "pyshoe:" + file.string();
  auto src = io::open_source(spec);
  const nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, spec);
  std::vector<nav::ImuSample> out;
  Frame f;
  while (src->next(f)) conv.convert(f, out.emplace_back());
  return out;
}

double tuning_mean(const std::vector<double>& v, std::size_t first, std::size_t step) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t i = first; i < v.size(); i += step, ++n) s += v[i];
  return s / static_cast<double>(n);
}

}  // namespace

TEST(ZuptTuning, GridRunsFromFloorToCeilingEightPerDecade) {
  nav::DetectorConfig c;
  const auto g = nav::auto_threshold_grid(c);
  ASSERT_EQ(g.size(), 35U);  // 10^2.75 .. 10^7
  EXPECT_NEAR(std::log10(g.front()), 2.75, 1e-12);
  EXPECT_DOUBLE_EQ(g.back(), 1e7);
  for (std::size_t i = 1; i < g.size(); ++i) EXPECT_NEAR(std::log10(g[i] / g[i - 1]), 0.125, 1e-9) << i;
  c.threshold_floor = 1e3;
  c.threshold_ceiling = 2e5;  // not on the 1/8-decade steps: the ceiling itself closes the grid
  const auto h = nav::auto_threshold_grid(c);
  EXPECT_DOUBLE_EQ(h.front(), 1e3);
  EXPECT_DOUBLE_EQ(h.back(), 2e5);
  EXPECT_LT(h[h.size() - 2], 2e5);
  c.threshold_ceiling = 1e2;
  EXPECT_THROW(nav::auto_threshold_grid(c), std::invalid_argument);
}

TEST(ZuptTuning, AutoIsRefusedWhereADetectorMustBeCausal) {
  try {
    nav::parse_detector_kind("auto");
    FAIL() << "auto accepted as a causal detector";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("whole recording"), std::string::npos) << e.what();
  }
  nav::NavConfig c;
  c.detector.kind = nav::kAutoDetector;
  EXPECT_THROW(nav::InsNavigator(c, nav::InsNavigator::Mode::zupt), std::invalid_argument);
  EXPECT_THROW(nav::make_navigator("zupt-ins", c), std::invalid_argument);
}

TEST(ZuptTuning, ChoiceIsTheSmallestResidualAndFollowsTheGait) {
  // A running trial and a slow shuffle: the chosen thresholds are inside the grid and decades apart
  // (measured 1.8e6 and 1.8e3), each the candidate whose updates met the smallest velocity.
  std::vector<double> chosen;
  for (const char* trial : {"2017-11-27-11-18-11.mat", "2018-02-09-11-19-39.mat"}) {
    const auto samples = tuning_samples(kTuningPyShoe / trial);
    std::size_t calls = 0;
    const auto c = nav::choose_zupt_threshold(samples, nav::NavConfig{}, nav::NavInit{},
                                              [&calls](std::size_t done, std::size_t total) {
                                                ++calls;
                                                EXPECT_EQ(done, calls);
                                                EXPECT_EQ(total, 35U);
                                              });
    EXPECT_EQ(calls, 35U);
    ASSERT_EQ(c.candidates.size(), 35U);
    const auto best = std::min_element(c.candidates.begin(), c.candidates.end(),
                                       [](const auto& a, const auto& b) { return a.residual_mps < b.residual_mps; });
    EXPECT_EQ(best->threshold, c.threshold) << trial;
    EXPECT_GT(best->zupts, 1000U) << trial;
    EXPECT_TRUE(std::isfinite(best->residual_mps));
    EXPECT_GT(c.threshold, c.candidates.front().threshold) << trial;
    EXPECT_LT(c.threshold, c.candidates.back().threshold) << trial;
    // More updates at every higher threshold (a higher threshold calls more samples still).
    for (std::size_t i = 1; i < c.candidates.size(); ++i)
      EXPECT_GE(c.candidates[i].zupts, c.candidates[i - 1].zupts) << trial << " " << i;
    chosen.push_back(c.threshold);
  }
  EXPECT_GT(chosen[0], 100.0 * chosen[1]);
}

TEST(ZuptTuning, NavigateReportsTheChoiceAndRefusesOtherMethods) {
  const test::ScratchDir d("zupt-auto");
  const fs::path cfg = d / "auto.yaml";
  std::ofstream(cfg) << "detector:\n  kind: auto\n";
  const std::string trial = (kTuningPyShoe / "2017-11-22-11-22-03.mat").string();
  auto r = test::run_memsnav("navigate '" + trial + "' --method zupt-ins --config '" + cfg.string() + "' --json",
                             test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("detector_auto")) << r.out;
  const auto& c = j["detector_auto"]["candidates"];
  ASSERT_EQ(c.size(), 35U);
  const double chosen = j["detector_auto"]["threshold"].get<double>();
  double best = 1e300;
  for (const auto& k : c)
    if (!k["residual_mps"].is_null()) best = std::min(best, k["residual_mps"].get<double>());
  bool found = false;
  for (const auto& k : c)
    if (k["threshold"].get<double>() == chosen) {
      found = true;
      EXPECT_EQ(k["residual_mps"].get<double>(), best);
    }
  EXPECT_TRUE(found);
  // The bundled overlay by name says the same.
  r = test::run_memsnav("navigate '" + trial + "' --method zupt-ins --config foot-mounted-auto");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Detector auto: SHOE threshold"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("m/s, cubic mean"), std::string::npos) << r.out;
  // Another method with the auto detector: a usage error naming the option, not a crash or a silent default.
  r = test::run_memsnav("navigate '" + trial + "' --method pdr --config '" + cfg.string() + "'");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_NE(r.out.find("--method"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("needs method zupt-ins"), std::string::npos) << r.out;
  // A threshold beside auto would be ignored: refused, naming the key.
  const fs::path both = d / "both.yaml";
  std::ofstream(both) << "detector:\n  kind: auto\n  threshold: 5e4\n";
  r = test::run_memsnav("navigate '" + trial + "' --method zupt-ins --config '" + both.string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("detector.threshold"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("chooses the threshold itself"), std::string::npos) << r.out;
}

TEST(ZuptTuning, AutoRefusesADeviceThatStreamsUntilStopped) {
  // Reading "the whole recording" of a device would never end and hold every frame: refused up front.
  io::register_source_scheme("zupt-auto-device", [](const std::string& rest, const io::SourceOptions& o) {
    return std::unique_ptr<Source>(std::make_unique<test::DeviceReplay>(io::open_source("pyshoe:" + rest, o)));
  });
  app::NavigateRequest q;
  q.source = "zupt-auto-device:" + (kTuningPyShoe / "2017-11-22-11-22-03.mat").string();
  q.method = "zupt-ins";
  q.config.detector.kind = nav::kAutoDetector;
  try {
    (void)app::navigate(q);
    FAIL() << "auto accepted on a device source";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "source");
    EXPECT_NE(std::string(e.what()).find("streams until stopped"), std::string::npos) << e.what();
  }
  q.config.detector.kind = "adaptive";  // the causal detector runs on it
  EXPECT_GT(app::navigate(q).samples, 1000U);
}

TEST(ZuptTuningData, PyShoeMeanArmseWithTheAutoDetectorLong) {
  // The 28 VICON trials through app::evaluate: measured mean 2-D ARMSE 0.0574 m (odd-numbered trials
  // in file order 0.0560, even 0.0587; the cubic mean was chosen on the odd half), against 0.0801 m
  // for the causal adaptive default and the publisher's 0.0557 with SHOE tuned per trial on the truth.
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(kTuningPyShoe))
    if (e.path().extension() == ".mat") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 28U);
  std::vector<double> mean_auto, mean_adaptive;
  for (const char* kind : {"auto", "adaptive"}) {
    app::EvaluateRequest q;
    q.sources = files;
    q.navigate.method = "zupt-ins";
    q.navigate.config.detector.kind = kind;
    const auto r = app::evaluate(q);
    std::vector<double> a;
    for (const auto& row : r.rows) {
      ASSERT_TRUE(row.armse_2d_m) << row.source;
      EXPECT_EQ(row.detector_threshold.has_value(), std::string(kind) == "auto") << row.source;
      a.push_back(*row.armse_2d_m);
    }
    auto& out = std::string(kind) == "auto" ? mean_auto : mean_adaptive;
    out = {tuning_mean(a, 0, 1), tuning_mean(a, 0, 2), tuning_mean(a, 1, 2)};
  }
  RecordProperty("mean_armse_auto_m", std::to_string(mean_auto[0]));
  EXPECT_LT(mean_auto[0], 0.059);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_LT(mean_auto[i], mean_adaptive[i]) << "all, odd, even: " << i;
}
