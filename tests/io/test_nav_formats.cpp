// Readers of the real walking data through the one reading path: PyShoe .mat (libmatio), the x-io
// NGIMU CSV, and the generic column/unit/axis map. Expected counts and values come from the data's own
// index (pyshoe-vicon/index.csv) or from the file's text read independently here, never typed in.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "expect_error.hpp"
#include "io_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/channel_map.hpp"
#include "memsnav/io/formats/pyshoe_mat.hpp"
#include "memsnav/io/formats/xio.hpp"
#include "memsnav/io/reference.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/imu_sample.hpp"

using namespace memsnav;
using memsnav::test::kShared;
using memsnav::test::write_file;

namespace {
using memsnav::test::catch_input;

std::vector<std::string> split(const std::string& line, char d = ',') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, d)) out.push_back(x);
  return out;
}

std::string info_extra(const RecordingInfo& i, const std::string& key) {
  for (const auto& [k, v] : i.extra)
    if (k == key) return v;
  return {};
}

const std::filesystem::path kPyshoe = kShared / "pyshoe-vicon";
const std::filesystem::path kXio = kShared / "xio-ngimu-loop" / "short_walk.csv";
}  // namespace

// Every trial: sample count and duration from index.csv, 200 Hz, FRD at rest (f about (0, 0, -g) after
// the conversion, whatever the sensor's sign), the publisher's error carried in the info.
TEST(PyShoeMat, EveryTrialMatchesIndexAndRestsInFrd) {
  std::ifstream idx(kPyshoe / "index.csv");
  std::string line;
  std::getline(idx, line);
  const auto head = split(line);
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  std::size_t trials = 0, flipped = 0;
  while (std::getline(idx, line)) {
    const auto row = split(line);
    const std::string file = (kPyshoe / (row[0] + ".mat")).string();
    auto src = io::open_source(file);  // bare path: detected
    ASSERT_EQ(src->layout().size(), 6U);
    nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, file);
    ASSERT_TRUE(conv.present() == (nav::kAccX | nav::kAccY | nav::kAccZ | nav::kGyroX | nav::kGyroY | nav::kGyroZ));
    Frame f;
    std::size_t n = 0;
    Eigen::Vector3d f0 = Eigen::Vector3d::Zero();
    std::int64_t t0 = 0, t1 = 0;
    while (src->next(f)) {
      const auto s = conv.convert(f);
      if (n == 0) t0 = f.t_ns;
      if (n < 100) f0 += s.f_ib_b / 100.0;
      t1 = f.t_ns;
      ++n;
    }
    EXPECT_EQ(n, std::stoul(row[col("n")])) << file;
    EXPECT_NEAR(static_cast<double>(t1 - t0) * 1e-9, std::stod(row[col("dur_s")]), 0.01) << file;
    EXPECT_NEAR(1e9 / static_cast<double>(src->time_axis()->median_dt_ns()), 200.0, 1.0) << file;
    EXPECT_LT(f0.z(), -0.85 * 9.80665) << file;
    EXPECT_LT(std::hypot(f0.x(), f0.y()), 0.5 * 9.80665) << file;
    EXPECT_NEAR(std::stod(info_extra(src->info(), "trial_error_shoe_m")), std::stod(row[col("trial_error_1_shoe")]),
                1e-9)
        << file;
    if (info_extra(src->info(), "frame").find("-z") != std::string::npos) ++flipped;
    ++trials;
  }
  EXPECT_EQ(trials, 28U);
  EXPECT_GE(flipped, 1U);  // the 2018-02-22 trials read +g on z
  EXPECT_LT(flipped, trials);
}

// The first sample equals the file's (sensor axes = FRD for a trial that reads -g on z, and y, z negated
// for one reading +g), and the scheme name opens the same file.
TEST(PyShoeMat, FirstSampleIsTheFilesRotated) {
  for (const char* name : {"2017-11-22-11-22-03.mat", "2018-02-22-10-10-29.mat"}) {
    const auto path = kPyshoe / name;
    const io::PyShoeTrial t = io::read_pyshoe_mat(path);
    auto src = io::open_source("pyshoe:" + path.string());
    Frame f;
    ASSERT_TRUE(src->next(f));
    const double sz = t.imu[0][2] < 0 ? 1.0 : -1.0;  // sensor z down or up at rest
    EXPECT_DOUBLE_EQ(f.value[0], t.imu[0][0]);
    EXPECT_DOUBLE_EQ(f.value[1], sz * t.imu[0][1]);
    EXPECT_DOUBLE_EQ(f.value[2], sz * t.imu[0][2]);
    EXPECT_DOUBLE_EQ(f.value[5], sz * t.imu[0][5]);
    EXPECT_EQ(f.t_ns, std::llround(t.ts_s[0] * 1e9));
    EXPECT_EQ(t.gt_m.size(), t.ts_s.size());
    EXPECT_EQ(t.trial_error_m.size(), 5U);
  }
}

TEST(PyShoeMat, FrameFromRest) {
  const double g = 9.80665;
  EXPECT_TRUE(io::frd_from_rest({0.1, 0.2, -g})->identity());
  const auto up = io::frd_from_rest({0.1, 0.2, g});
  EXPECT_EQ(up->text(), "x, -y, -z");
  const auto xdown = io::frd_from_rest({-g, 0.3, 0.1});  // sensor x points down
  const Eigen::Vector3d fb = xdown->apply({-g, 0.3, 0.1});
  EXPECT_DOUBLE_EQ(fb.z(), -g);
  const auto ydown = io::frd_from_rest({0.3, g, 0.1});  // sensor y points up
  EXPECT_DOUBLE_EQ(ydown->apply({0.3, g, 0.1}).z(), -g);
  EXPECT_FALSE(io::frd_from_rest({0.0, 0.0, 0.2 * g}));
}

TEST(PyShoeMat, TruncatedFileIsAnInputError) {
  const auto src_path = kPyshoe / "2017-11-22-11-22-03.mat";
  std::string bytes(static_cast<std::size_t>(std::filesystem::file_size(src_path)), '\0');
  std::ifstream(src_path, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto p = write_file("trunc/trial.mat", bytes.substr(0, bytes.size() / 3));
  const InputError e = catch_input([&] { io::PyShoeMatSource s(p); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_FALSE(e.field().empty()) << e.what();
  EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.what();
  // A bare path that is not MATLAB falls back to the csv reader; the explicit scheme refuses it.
  const auto txt = write_file("trunc/text.mat", "1 2 3 4\n2 3 4 5\n");
  io::SourceOptions o;
  o.table_rate_hz = 100.0;
  EXPECT_NO_THROW((void)io::open_source(txt.string(), o));
  EXPECT_THROW((void)io::open_source("pyshoe:" + txt.string()), InputError);
}

TEST(PyShoeMat, AVersionWordOtherThanV5IsRefusedBeforeLibmatioSeesIt) {
  // libmatio takes a file whose version word is not 0x0100 for MATLAB v4 and trusts its headers (a
  // fuzzed 1 kB file made it allocate 1.8 GB): the reader refuses such a file itself, naming the bytes.
  const auto src_path = kPyshoe / "2017-11-22-11-22-03.mat";
  std::string bytes(static_cast<std::size_t>(std::filesystem::file_size(src_path)), '\0');
  std::ifstream(src_path, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_EQ(bytes.substr(124, 4), std::string("\x00\x01IM", 4));
  EXPECT_NO_THROW((void)io::read_pyshoe_mat(write_file("version/good.mat", bytes), false));
  bytes[125] = '\0';
  const auto p = write_file("version/v0.mat", bytes);
  const InputError e = catch_input([&] { (void)io::read_pyshoe_mat(p, false); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_NE(e.message().find("version 0x0100"), std::string::npos) << e.what();
}

TEST(PyShoeMat, NotStartingAtRestIsAnInputError) {
  // read_pyshoe_mat's variables are fine, but a source whose first 0.5 s is not near 1 g is refused
  // by the frame rule (checked on the rule itself: the source uses frd_from_rest).
  EXPECT_FALSE(io::frd_from_rest({20.0, 0.0, 0.0}).has_value());
}

// --- x-io NGIMU ------------------------------------------------------------------------------------

TEST(XioNgimu, ShortWalkCountsDuplicatesAndFrd) {
  std::ifstream in(kXio);
  ASSERT_TRUE(in.is_open()) << kXio;
  std::string header, first, line, last;
  std::getline(in, header);
  ASSERT_TRUE(std::getline(in, first)) << kXio << ": no data row";
  std::size_t rows = 1, dups = 0;
  double prev_t = std::stod(split(first)[0]);
  while (std::getline(in, line)) {
    ++rows;
    const double t = std::stod(split(line)[0]);
    if (t == prev_t) ++dups;
    prev_t = t;
    last = line;
  }
  auto src = io::open_source(kXio.string());  // detected by its header
  ASSERT_EQ(src->layout().size(), 6U);
  nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, kXio.string());
  Frame f;
  std::size_t n = 0;
  std::int64_t prev = -1;
  nav::ImuSample s0, sl;
  Eigen::Vector3d f_rest = Eigen::Vector3d::Zero();
  while (src->next(f)) {
    EXPECT_GT(f.t_ns, prev);
    prev = f.t_ns;
    const auto s = conv.convert(f);
    if (n == 0) s0 = s;
    if (n < 200) f_rest += s.f_ib_b / 200.0;
    sl = s;
    ++n;
  }
  EXPECT_EQ(n, rows);
  EXPECT_GT(dups, 0U);
  EXPECT_EQ(src->stats().duplicate_times, dups);
  const auto v0 = split(first), vl = split(last);
  const double g = 9.80665, d2r = M_PI / 180.0;
  EXPECT_NEAR(s0.f_ib_b.x(), std::stod(v0[4]) * g, 1e-9);
  EXPECT_NEAR(s0.f_ib_b.y(), -std::stod(v0[5]) * g, 1e-9);
  EXPECT_NEAR(s0.f_ib_b.z(), -std::stod(v0[6]) * g, 1e-9);
  EXPECT_NEAR(s0.w_ib_b.x(), std::stod(v0[1]) * d2r, 1e-12);
  EXPECT_NEAR(s0.w_ib_b.z(), -std::stod(v0[3]) * d2r, 1e-12);
  EXPECT_NEAR(sl.f_ib_b.z(), -std::stod(vl[6]) * g, 1e-9);
  EXPECT_EQ(sl.t_ns, std::llround(std::stod(vl[0]) * 1e9));
  // At rest in FRD: z down reads about -g (the unit is tilted: z is the largest, not all of it).
  EXPECT_LT(f_rest.z(), -0.7 * g);
  EXPECT_NEAR(f_rest.norm(), g, 0.05 * g);
  // Median rate about 400 Hz.
  EXPECT_NEAR(1e9 / static_cast<double>(src->time_axis()->median_dt_ns()), 400.0, 10.0);
}

TEST(XioNgimu, KeepPolicyKeepsEqualTimes) {
  io::SourceOptions o;
  o.time.duplicates = TimeAxisOptions::Duplicates::keep;
  auto src = io::open_source("xio:" + kXio.string(), o);
  Frame f;
  std::int64_t prev = -1;
  std::size_t equal = 0;
  while (src->next(f)) {
    equal += f.t_ns == prev;
    prev = f.t_ns;
  }
  EXPECT_EQ(equal, src->stats().duplicate_times);
  EXPECT_GT(equal, 0U);
}

TEST(XioNgimu, WrongHeaderIsRefusedByTheScheme) {
  const auto p = write_file("xio/other.csv", "t_s,acc_x_g\n0,1\n");
  const InputError e = catch_input([&] { (void)io::open_source("xio:" + p.string()); });
  EXPECT_EQ(e.line(), 1U);
}

// --- generic column map ------------------------------------------------------------------------------

TEST(ChannelMap, ParsesSignsUnitsAndRoundTrips) {
  const auto m = io::parse_channel_map("t=Time (s), acc_x=Accelerometer X (g):g, acc_y=-Accelerometer Y (g), gyro_z=-c6:dps");
  ASSERT_EQ(m.entries.size(), 4U);
  EXPECT_EQ(m.find("acc_y")->sign, -1.0);
  EXPECT_EQ(m.find("acc_y")->column, "Accelerometer Y (g)");
  EXPECT_FALSE(m.find("acc_y")->unit.has_value());
  EXPECT_EQ(*m.find("gyro_z")->unit, Unit::dps);
  EXPECT_EQ(m.find("gyro_z")->column, "c6");
  const auto again = io::parse_channel_map(m.text());
  EXPECT_EQ(again.text(), m.text());
}

TEST(ChannelMap, YamlFormsEqualTheText) {
  const auto a = io::parse_channel_map("acc_x=A:g, acc_y=-B:mps2, t=T:ms");
  const auto b = io::channel_map_from_yaml("channels:\n  acc_x: \"A:g\"\n  acc_y: {column: B, unit: mps2, sign: -1}\n  t: T:ms\n");
  const auto c = io::channel_map_from_yaml("\"acc_x=A:g, acc_y=-B:mps2, t=T:ms\"");
  EXPECT_EQ(a.text(), b.text());
  EXPECT_EQ(a.text(), c.text());
}

TEST(ChannelMap, ErrorsNameTheField) {
  EXPECT_EQ(catch_input([] { io::parse_channel_map("accel_x=A:g"); }).field(), "accel_x");
  EXPECT_EQ(catch_input([] { io::parse_channel_map("acc_x=A:furlongs"); }).field(), "acc_x");
  EXPECT_EQ(catch_input([] { io::parse_channel_map("gyro_x=A:g"); }).field(), "gyro_x");  // wrong quantity
  EXPECT_EQ(catch_input([] { io::parse_channel_map("acc_x=A:g, acc_x=B:g"); }).field(), "acc_x");
  EXPECT_EQ(catch_input([] { io::parse_channel_map("acc_x"); }).field(), "channel_map");
  EXPECT_EQ(catch_input([] { io::parse_channel_map("t=-T:s"); }).field(), "t");
  const InputError y = catch_input([] { io::channel_map_from_yaml("acc_x: {colum: A}\n"); });
  EXPECT_EQ(y.field(), "acc_x.colum");
  EXPECT_EQ(y.line(), 1U);
}

// A user's logger: no header, acc in mg with y and z flipped, gyro in deg/s, time in ms.
TEST(ChannelMap, CsvSourceAppliesTheMap) {
  const auto p = write_file("map/logger.csv", "garbage line\n0,100,-200,-1000,1.5,2,3\n10,110,-210,-1010,1.5,2,3\n");
  io::SourceOptions o;
  o.skip_rows = 1;
  o.header = false;
  o.channel_map = io::parse_channel_map("t=c0:ms, acc_x=c1:mg, acc_y=-c2:mg, acc_z=-c3:mg, gyro_z=-c6:dps");
  auto src = io::open_source("csv:" + p.string(), o);
  ASSERT_EQ(src->layout().size(), 4U);
  EXPECT_EQ(src->layout().channels[1].name, "acc_y_mg");
  nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, p.string());
  Frame f;
  ASSERT_TRUE(src->next(f));
  ASSERT_TRUE(src->next(f));
  const auto s = conv.convert(f);
  EXPECT_EQ(s.t_ns, 10'000'000);
  EXPECT_NEAR(s.f_ib_b.y(), 0.210 * 9.80665, 1e-12);
  EXPECT_NEAR(s.f_ib_b.z(), 1.010 * 9.80665, 1e-12);
  EXPECT_NEAR(s.w_ib_b.z(), -3.0 * M_PI / 180.0, 1e-12);
}

TEST(ChannelMap, UnknownColumnNamesTheOutputAndListsColumns) {
  const auto p = write_file("map/named.csv", "time,ax,ay\n0,1,2\n");
  io::SourceOptions o;
  o.channel_map = io::parse_channel_map("acc_x=ax:g, acc_y=AY:g");
  const InputError e = catch_input([&] { (void)io::open_source(p.string(), o); });
  EXPECT_EQ(e.field(), "acc_y");
  EXPECT_EQ(e.line(), 1U);
  EXPECT_NE(e.message().find("'ax'"), std::string::npos) << e.message();
  o.channel_map = io::parse_channel_map("acc_x=ax");  // no unit in the name or the map
  EXPECT_EQ(catch_input([&] { (void)io::open_source(p.string(), o); }).field(), "acc_x");
}

// --- hand-written MATLAB v5 files: wrong variables ---------------------------------------------------

namespace {
// A minimal uncompressed MATLAB v5 file of double matrices (column-major values), written byte by byte
// from the format's documented layout so the malformed cases need no MATLAB.
struct MatVar {
  std::string name;
  std::uint32_t rows, cols;
  std::vector<double> data;  // column-major
};
void put32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void pad8(std::string& s) {
  while (s.size() % 8) s.push_back('\0');
}
std::filesystem::path write_mat(const std::string& name, const std::vector<MatVar>& vars) {
  std::string s(116, ' ');
  s.replace(0, 28, "MATLAB 5.0 MAT-file, memsnav");
  s.append(8, '\0');
  s.push_back('\x00');
  s.push_back('\x01');  // version 0x0100
  s += "IM";            // little-endian marker
  for (const auto& v : vars) {
    std::string body;
    put32(body, 6);  // miUINT32 array flags
    put32(body, 8);
    put32(body, 6);  // mxDOUBLE_CLASS
    put32(body, 0);
    put32(body, 5);  // miINT32 dimensions
    put32(body, 8);
    put32(body, v.rows);
    put32(body, v.cols);
    put32(body, 1);  // miINT8 name
    put32(body, static_cast<std::uint32_t>(v.name.size()));
    body += v.name;
    pad8(body);
    put32(body, 9);  // miDOUBLE real part
    put32(body, static_cast<std::uint32_t>(v.data.size() * 8));
    body.append(reinterpret_cast<const char*>(v.data.data()), v.data.size() * 8);
    pad8(body);
    put32(s, 14);  // miMATRIX
    put32(s, static_cast<std::uint32_t>(body.size()));
    s += body;
  }
  return write_file("mat/" + name, s);
}
// n samples at 200 Hz, still, with specific force f (m/s^2, sensor axes) and 6 columns (or `cols`).
std::vector<MatVar> still_trial(std::size_t n, const Eigen::Vector3d& f, std::uint32_t cols = 6) {
  MatVar ts{"ts", 1, static_cast<std::uint32_t>(n), {}}, imu{"imu", static_cast<std::uint32_t>(n), cols, {}};
  for (std::size_t i = 0; i < n; ++i) ts.data.push_back(0.005 * static_cast<double>(i + 1));
  for (std::uint32_t c = 0; c < cols; ++c)
    for (std::size_t i = 0; i < n; ++i) imu.data.push_back(c < 3 ? f[c] : 0.01 * c);
  return {imu, ts};
}
}  // namespace

TEST(PyShoeMat, HandWrittenFileReadsAndTurnsToFrd) {
  const auto p = write_mat("up.mat", still_trial(300, {0.5, -0.2, 9.79}));  // z up
  auto src = io::open_source(p.string());  // detected: .mat with imu and ts
  Frame f;
  ASSERT_TRUE(src->next(f));
  EXPECT_DOUBLE_EQ(f.value[1], 0.2);
  EXPECT_DOUBLE_EQ(f.value[2], -9.79);
  EXPECT_DOUBLE_EQ(f.value[4], -0.04);  // gyro y negated too
  EXPECT_EQ(f.t_ns, 5'000'000);
}

TEST(PyShoeMat, WrongVariablesNameTheVariable) {
  const auto five = write_mat("five.mat", still_trial(50, {0, 0, -9.8}, 5));
  EXPECT_EQ(catch_input([&] { io::PyShoeMatSource s(five); }).field(), "imu");
  auto v = still_trial(50, {0, 0, -9.8});
  v[1].data.pop_back();
  v[1].cols = 49;  // ts shorter than imu
  EXPECT_EQ(catch_input([&] { io::PyShoeMatSource s(write_mat("short.mat", v)); }).field(), "imu");
  v = still_trial(50, {0, 0, -9.8});
  v[0].data[7] = std::nan("");
  const InputError nan = catch_input([&] { io::PyShoeMatSource s(write_mat("nan.mat", v)); });
  EXPECT_EQ(nan.field(), "imu");
  EXPECT_NE(nan.message().find("row 8"), std::string::npos) << nan.message();
  v = still_trial(50, {0, 0, -9.8});
  v[1].name = "time";  // no ts
  const InputError nots = catch_input([&] { io::PyShoeMatSource s(write_mat("nots.mat", v)); });
  EXPECT_EQ(nots.field(), "ts");
  EXPECT_NE(nots.message().find("time"), std::string::npos) << nots.message();  // lists what is there
  v = still_trial(50, {0, 0, -9.8});
  v[1].data[10] = v[1].data[9];  // repeated time: the one time-axis check
  EXPECT_EQ(catch_input([&] { io::PyShoeMatSource s(write_mat("dup.mat", v)); }).field(), "ts");
  // Not still at the start: the axis convention cannot be read.
  EXPECT_EQ(catch_input([&] { io::PyShoeMatSource s(write_mat("moving.mat", still_trial(50, {25, 0, 0}))); }).field(),
            "imu");
  // No gt: a reference track cannot be made.
  EXPECT_EQ(catch_input([&] { io::reference_from_pyshoe(five); }).field(), "gt");
}
