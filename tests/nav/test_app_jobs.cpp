// The app jobs that take a navigator by name: request fields named in errors, planar through process
// with each bias source, and the experiment job's method list.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <vector>
#include <string>

#include "memsnav/app/experiment.hpp"
#include "memsnav/app/process.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace memsnav;

namespace {
const fs::path kGolden = fs::path(MEMSNAV_SOURCE_DIR) / "tests/legacy/data/golden";

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const app::RequestError& e) {
    return e.field();
  }
  return "<no RequestError>";
}
}  // namespace

TEST(AppProcess, RequestErrorsNameTheField) {
  app::ProcessRequest q;
  q.dir = kGolden;
  q.write_outputs = false;
  q.method = "nosuch";
  EXPECT_EQ(field_of([&] { app::process(q); }), "method");
  q.method = "planar";
  q.adc_bits = 0;
  EXPECT_EQ(field_of([&] { app::process(q); }), "adc_bits");
  q.adc_bits.reset();
  q.vref_V = -1.0;
  EXPECT_EQ(field_of([&] { app::process(q); }), "vref_V");
}

TEST(AppProcess, PlanarUsesTheSameBiasAsLegacy) {
  const test::ScratchDir d("app-process");
  for (const std::size_t first : {std::size_t{0}, std::size_t{10}}) {
    app::ProcessRequest q;
    q.dir = kGolden;
    q.out = d / ("o" + std::to_string(first));
    q.calibrate_first = first;
    q.method = "planar";
    const auto p = app::process(q);
    q.method = "legacy";
    q.write_outputs = false;
    const auto l = app::process(q);
    EXPECT_EQ(p.bias_source, first ? io::BiasSource::first_samples : io::BiasSource::cal_file);
    EXPECT_EQ(p.bias.acc_x_V, l.bias.acc_x_V);
    EXPECT_EQ(p.bias.gyro_V, l.bias.gyro_V);
    EXPECT_EQ(p.samples, 60U);
    EXPECT_EQ(p.files, (std::vector<std::string>{app::kTrajectoryFile}));
    EXPECT_TRUE(fs::exists(*q.out / app::kTrajectoryFile));
    EXPECT_TRUE(l.files.empty());
  }
  // A given bias wins over cal.txt.
  app::ProcessRequest q;
  q.dir = kGolden;
  q.method = "planar";
  q.write_outputs = false;
  q.bias = legacy::Bias{2.5, 2.5, 2.5};
  EXPECT_EQ(app::process(q).bias_source, io::BiasSource::given);
}

TEST(AppExperiment, MethodsAndFieldErrors) {
  app::ExperimentRequest q;
  q.name = "stationary";
  q.runs = 2;
  q.method = "planar";
  const auto r = app::run_experiments(q);
  ASSERT_EQ(r.results.size(), 1U);
  EXPECT_EQ(r.results[0].method, "planar");
  EXPECT_FALSE(r.tables.empty());
  q.method = "nosuch";
  EXPECT_EQ(field_of([&] { app::run_experiments(q); }), "method");
  q.method.clear();
  q.runs = 0;
  EXPECT_EQ(field_of([&] { app::run_experiments(q); }), "runs");
  q.runs = 1;
  q.switches = {"white_noise=on", "nosuch=on"};
  EXPECT_EQ(field_of([&] { app::run_experiments(q); }), "switches[1]");
  q.switches.clear();
  q.name = "nosuch";
  EXPECT_EQ(field_of([&] { app::run_experiments(q); }), "name");
}
