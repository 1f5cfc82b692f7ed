// Calibration file round trip, format errors, and the never-overwriting versioned store.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "scratch.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  static const memsnav::test::ScratchDir root("calib-store");
  const auto d = root / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

io::CalibrationRecord sample_record() {
  io::CalibrationRecord r;
  r.sensor_serial = "unit-01";
  r.profile = "testbed-2007";
  r.created_utc = "2007-04-24T12:00:00Z";
  r.method = "bias-average";
  r.sources.push_back({"/data/still.csv", 12345, "2007-04-24T11:59:00Z", "still"});
  r.parameters = {{"gyro_z_bias_V", 2.603519}, {"acc_x_bias_V", 2.512}, {"tiny", 1.2345678901234567e-13}};
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6.000000000000001;
  r.matrices["misalignment"] = m;
  r.notes = {"50 samples per channel", "quoted: \"x\": y"};
  return r;
}
}  // namespace

TEST(CalibrationFile, RoundTripIsExact) {
  const auto r = sample_record();
  const auto back = io::parse_calibration(io::to_yaml(r), "mem.yaml");
  EXPECT_EQ(back.sensor_serial, r.sensor_serial);
  EXPECT_EQ(back.profile, r.profile);
  EXPECT_EQ(back.created_utc, r.created_utc);
  EXPECT_EQ(back.method, r.method);
  ASSERT_EQ(back.sources.size(), 1U);
  EXPECT_EQ(back.sources[0].path, "/data/still.csv");
  EXPECT_EQ(back.sources[0].size_bytes, 12345U);
  EXPECT_EQ(back.sources[0].role, "still");
  ASSERT_EQ(back.parameters.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.parameters[i].first, r.parameters[i].first);  // order kept
    EXPECT_EQ(back.parameters[i].second, r.parameters[i].second);  // bit-exact (17 digits)
  }
  ASSERT_EQ(back.matrices.count("misalignment"), 1U);
  EXPECT_EQ(back.matrices.at("misalignment"), r.matrices.at("misalignment"));
  EXPECT_EQ(back.notes, r.notes);
  EXPECT_EQ(back.parameter("acc_x_bias_V"), 2.512);
  EXPECT_FALSE(back.parameter("nope").has_value());
}

TEST(CalibrationFile, ErrorsNameLineAndKey) {
  const std::string good = io::to_yaml(sample_record());
  auto expect = [](const std::string& text, const std::string& field) {
    try {
      (void)io::parse_calibration(text, "c.yaml");
      ADD_FAILURE() << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "c.yaml");
      EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    }
  };
  expect(good + "colour: red\n", "colour");
  std::string t = good;
  t.replace(t.find("2.512"), 5, "2.5x2");
  expect(t, "parameters.acc_x_bias_V");
  std::string no_method = good;
  no_method.replace(no_method.find("method:"), 7, "methox:");
  expect(no_method, "methox");
  expect("format_version: 1\nsensor_serial: a\ncreated_utc: 2007-04-24T12:00:00Z\nmethod: m\n", "parameters");
  expect("format_version: 2\n", "format_version");
  expect("format_version: 1\nsensor_serial: ../etc\ncreated_utc: 2007-04-24T12:00:00Z\nmethod: m\nparameters: {}\n",
         "sensor_serial");
  expect("format_version: 1\nsensor_serial: a\ncreated_utc: yesterday\nmethod: m\nparameters: {}\n", "created_utc");
  expect("format_version: 1\nsensor_serial: a\ncreated_utc: 2007-04-24T12:00:00Z\nmethod: m\nparameters: {}\n"
         "matrices: {m: {rows: 2, cols: 2, data: [1, 2, 3]}}\n",
         "matrices.m.data");
  try {
    (void)io::parse_calibration("format_version: 1\nsensor_serial: a\nparameters:\n  x: 1\n  y: nan\n", "c.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5U);
    EXPECT_EQ(e.field(), "parameters.y");
  }
}

TEST(CalibrationStore, SaveNeverOverwritesAndVersions) {
  const auto root = fresh_dir("versions");
  io::CalibrationStore store(root);
  auto r = sample_record();
  const std::string id1 = store.save(r);
  EXPECT_EQ(id1, "unit-01/20070424T120000Z_bias-average");
  EXPECT_TRUE(fs::is_regular_file(root / "unit-01" / "20070424T120000Z_bias-average.yaml"));
  r.parameters[0].second = 2.7;
  const std::string id2 = store.save(r);  // same second, same method: a new version, not an overwrite
  EXPECT_EQ(id2, "unit-01/20070424T120000Z_bias-average_2");
  EXPECT_EQ(store.load(id1).parameters[0].second, 2.603519);
  EXPECT_EQ(store.load(id2).parameters[0].second, 2.7);
  r.created_utc = "2007-04-25T08:00:00Z";
  r.method = "tumble-1g";
  const std::string id3 = store.save(r);
  r.created_utc = "2007-04-26T08:00:00Z";
  r.sensor_serial = "unit-02";
  const std::string id4 = store.save(r);
  EXPECT_EQ(store.list("unit-01"), (std::vector<std::string>{id1, id2, id3}));
  EXPECT_EQ(store.list().size(), 4U);
  EXPECT_EQ(store.latest("unit-01"), id3);
  EXPECT_EQ(store.latest("unit-01", "bias-average"), id2);
  EXPECT_EQ(store.latest("unit-02"), id4);
  EXPECT_FALSE(store.latest("unit-03").has_value());
  EXPECT_FALSE(store.latest("unit-01", "gyro-rate").has_value());
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(root))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
  EXPECT_THROW(store.load("unit-01/../../etc"), InputError);
  EXPECT_THROW(store.load("unit-01/20000101T000000Z_none"), InputError);
  // An empty created_utc is filled with now; a bad serial is refused before anything is written.
  r.created_utc.clear();
  const std::string id5 = store.save(r);
  EXPECT_EQ(store.load(id5).created_utc.size(), 20U);
  r.sensor_serial = "bad/serial";
  EXPECT_THROW(store.save(r), InputError);
  fs::remove_all(root);
}

TEST(CalibrationStore, DescribeSource) {
  const auto d = fresh_dir("src");
  std::ofstream(d / "rec.csv") << "t_s,acc_x_counts\n0,512\n";
  const auto s = io::describe_source(d / "rec.csv", "still");
  EXPECT_EQ(s.size_bytes, 23U);
  EXPECT_EQ(s.mtime_utc.size(), 20U);
  EXPECT_EQ(s.role, "still");
  EXPECT_THROW(io::describe_source(d / "missing.csv", "x"), InputError);
  fs::remove_all(d);
}
