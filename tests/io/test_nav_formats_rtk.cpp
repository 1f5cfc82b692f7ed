// rtk-imu-walk: the raw IMU log (cut first/last lines, ticks -> GPS time through the .tag file), the
// publisher's _sf conversion, RTKLIB .pos fixes in local NED, reference tracks, magnetometer channels
// and the nudged-duplicate time policy. Expected counts come from the files' text read here.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "expect_error.hpp"
#include "io_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/formats/rtk.hpp"
#include "memsnav/io/reference.hpp"
#include "memsnav/io/rtklib_pos.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/geodesy.hpp"
#include "memsnav/nav/imu_sample.hpp"

using namespace memsnav;
using memsnav::test::kShared;
using memsnav::test::write_file;

namespace {
using memsnav::test::catch_input;
const std::filesystem::path kRtk = kShared / "rtk-imu-walk";

std::size_t count_fields(const std::string& l) { return static_cast<std::size_t>(std::count(l.begin(), l.end(), ',')) + 1; }
}  // namespace

TEST(RtkImuWalk, RawLogSkipsCutLinesAndMapsTicksToGpsTime) {
  // Complete lines (7 fields) of the file, and the first complete line's values.
  std::ifstream in(kRtk / "imu_1730.csv");
  std::string line, first;
  std::size_t complete = 0;
  while (std::getline(in, line))
    if (count_fields(line) == 7 && !line.empty() && line.back() != ',') {
      if (complete++ == 0) first = line;
    }
  auto raw = io::open_source("rtkimu:" + (kRtk / "imu_1730.csv").string());
  ASSERT_EQ(raw->layout().size(), 6U);
  nav::ImuConverter conv(raw->layout(), nav::FrontEnd{}, "raw");
  Frame f;
  std::size_t n = 0;
  std::int64_t t_first = 0;
  Eigen::Vector3d f_rest = Eigen::Vector3d::Zero();
  while (raw->next(f)) {
    const auto s = conv.convert(f);
    if (n == 0) {
      t_first = f.t_ns;
      std::vector<double> v;
      std::stringstream ss(first);
      std::string x;
      while (std::getline(ss, x, ',')) v.push_back(std::stod(x));
      EXPECT_NEAR(s.f_ib_b.x(), v[0] * 9.80665, 1e-12);
      EXPECT_NEAR(s.f_ib_b.y(), -v[1] * 9.80665, 1e-12);
      EXPECT_NEAR(s.f_ib_b.z(), -v[2] * 9.80665, 1e-12);
      EXPECT_NEAR(s.w_ib_b.z(), -v[5] * M_PI / 180.0, 1e-12);
    }
    if (n < 100) f_rest += s.f_ib_b / 100.0;
    ++n;
  }
  EXPECT_EQ(n, complete);
  EXPECT_LT(f_rest.z(), -0.95 * 9.80665);  // handheld, still and level at the start: FRD z reads -g
  bool cut = false;
  for (const auto& [k, v] : raw->info().extra) cut |= k == "truncated_last_line";
  EXPECT_TRUE(cut);
  // The publisher's _sf file starts at the same sample in GPS time: the tag mapping agrees with it.
  auto sf = io::open_source("rtkimu:" + (kRtk / "imu_1730_sf.csv").string());
  ASSERT_TRUE(sf->next(f));
  EXPECT_NEAR(static_cast<double>(t_first - f.t_ns) * 1e-9, 0.0, 0.05);
  EXPECT_GT(t_first, std::int64_t{1'700'000'000} * 1'000'000'000);  // GPST since 1970, not ticks
}

TEST(RtkImuWalk, TagMappingUsesCrlfCountsAndIsTight) {
  const auto tag = io::read_rtklib_tag(kRtk / "imu_1730.csv.tag");
  EXPECT_GT(tag.records.size(), 1000U);
  const auto g = io::rtk_tick_to_gps(kRtk / "imu_1730.csv", tag);
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->crlf);
  EXPECT_LT(g->latency_spread_ns, 50'000'000);  // one offset fits every record within 50 ms
  const auto bad = write_file("rtk/bad.tag", "TIMETAG RTKLIB\n");
  EXPECT_THROW(io::read_rtklib_tag(bad), InputError);
}

TEST(RtkImuWalk, SfLayoutIsFrdAndCountsRows) {
  std::ifstream in(kRtk / "imu_1730_sf.csv");
  std::string line;
  std::size_t rows = 0;
  while (std::getline(in, line)) rows += !line.empty();
  auto sf = io::open_source("rtkimu:" + (kRtk / "imu_1730_sf.csv").string());
  EXPECT_EQ(sf->layout().channels[3].name, "gyro_x_radps");
  Frame f;
  std::size_t n = 0;
  while (sf->next(f)) ++n;
  EXPECT_EQ(n, rows);
}

TEST(RtklibPos, ReadsEveryEpochWithQualityAndVelocity) {
  std::ifstream in(kRtk / "gnss_1730_sf.pos");
  std::string line;
  std::size_t epochs = 0, fixes = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::stringstream ss(line);
    std::string d, t, la, lo, h, q;
    ss >> d >> t >> la >> lo >> h >> q;
    ++epochs;
    fixes += std::stod(q) == 1.0;
  }
  const auto pos = io::read_rtklib_pos(kRtk / "gnss_1730_sf.pos");
  ASSERT_EQ(pos.epochs.size(), epochs);
  EXPECT_TRUE(pos.epochs[0].v_neu_mps.has_value());
  EXPECT_NEAR(static_cast<double>(pos.epochs[0].t_ns), io::gpst_seconds(2025, 8, 28, 17, 30, 39.749) * 1e9, 1e3);
  EXPECT_EQ(pos.epochs[0].t_ns % 1'000'000'000, 749'000'000);  // exact ms, no rounding through seconds
  io::PositionFixOptions o;
  o.max_q = 1;
  Eigen::Vector3d origin;
  const auto fx = io::position_fixes(pos, o, &origin);
  EXPECT_EQ(fx.size(), fixes);
  EXPECT_NEAR(fx[0].fix.p_nb_n.norm(), 0.0, 1e-9);
  EXPECT_NEAR(origin[0], pos.epochs[0].lat_deg, 1e-12);
  EXPECT_NEAR(fx[0].fix.sigma_m.x(), pos.epochs[0].sd_neu_m.x(), 1e-12);
  ASSERT_TRUE(fx[0].sd_v_n_mps && fx[0].v_n_mps);
  EXPECT_NEAR(fx[0].sd_v_n_mps->z(), (*pos.epochs[0].sd_v_neu_mps)[2], 1e-12);
  EXPECT_NEAR(fx[0].v_n_mps->z(), -(*pos.epochs[0].v_neu_mps)[2], 1e-12);  // down = -up
  // A backyard walk: every fix within 100 m of the first.
  for (const auto& f : fx) EXPECT_LT(f.fix.p_nb_n.norm(), 100.0);
  EXPECT_EQ(io::position_fixes(pos).size(), epochs);  // fix and float
}

TEST(RtklibPos, MalformedLinesNameLineAndField) {
  const std::string head = "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";
  const std::string ok = "2025/08/28 17:30:39.749 40.0966916 -105.1471665 1601.4350 1 25 0.0099 0.0099 0.0100 0 0 0 0 0\n";
  const auto p1 = write_file("pos/badlat.pos", head + ok + "2025/08/28 17:30:39.999 4O.09 -105.1471665 1601.4350 1 25 0.0099 0.0099 0.0100 0 0 0 0 0\n");
  auto e = catch_input([&] { io::read_rtklib_pos(p1); });
  EXPECT_EQ(e.line(), 3U);
  EXPECT_EQ(e.field(), "latitude(deg)");
  const auto p2 = write_file("pos/short.pos", head + ok + "2025/08/28 17:30:39.999 40.09 -105.14 1601.4 1 25 0.0099\n");
  e = catch_input([&] { io::read_rtklib_pos(p2); });
  EXPECT_EQ(e.line(), 3U);
  EXPECT_EQ(e.field(), "sde(m)");
  const auto p3 = write_file("pos/q.pos", head + "2025/08/28 17:30:39.749 40.09 -105.14 1601.4 9 25 0.01 0.01 0.01 0 0 0 0 0\n");
  EXPECT_EQ(catch_input([&] { io::read_rtklib_pos(p3); }).field(), "Q");
  std::string utc = head;
  utc.replace(utc.find("GPST"), 4, "UTC ");
  const auto p4 = write_file("pos/utc.pos", utc + ok);
  e = catch_input([&] { io::read_rtklib_pos(p4); });
  EXPECT_EQ(e.line(), 1U);
  const auto p5 = write_file("pos/back.pos", head + ok + ok);
  EXPECT_EQ(catch_input([&] { io::read_rtklib_pos(p5); }).line(), 3U);
  const auto p6 = write_file("pos/week.pos", head + "2368 318639.749 40.0966916 -105.1471665 1601.4350 2 25 0.01 0.01 0.01 0 0 0 0 0\n");
  const auto w = io::read_rtklib_pos(p6);
  EXPECT_NEAR(static_cast<double>(w.epochs[0].t_ns), io::gpst_seconds_from_week(2368, 318639.749) * 1e9, 1e3);
}

TEST(Geodesy, EcefAndLocalNed) {
  const Eigen::Vector3d eq = nav::geodetic_to_ecef(0, 0, 0);
  EXPECT_NEAR(eq.x(), nav::kWgs84A_m, 1e-6);
  const Eigen::Vector3d pole = nav::geodetic_to_ecef(M_PI / 2, 0, 0);
  EXPECT_NEAR(pole.z(), nav::kWgs84A_m * (1 - nav::kWgs84F), 1e-6);
  const double lat = 0.7, lon = -1.8;
  const Eigen::Vector3d back = nav::ecef_to_geodetic(nav::geodetic_to_ecef(lat, lon, 1600.0));
  EXPECT_NEAR(back.x(), lat, 1e-11);
  EXPECT_NEAR(back.z(), 1600.0, 1e-4);
  const nav::LocalNed ned(lat, lon, 1600.0);
  const Eigen::Vector3d up = ned.ned(lat, lon, 1601.0);
  EXPECT_NEAR(up.z(), -1.0, 1e-6);
  const Eigen::Vector3d north = ned.ned(lat + 1e-6, lon, 1600.0);
  EXPECT_GT(north.x(), 6.3);  // 1 urad of latitude is about 6.36 m
  EXPECT_LT(north.x(), 6.4);
  EXPECT_NEAR(north.y(), 0.0, 1e-6);
  const Eigen::Vector3d east = ned.ned(lat, lon + 1e-6, 1600.0);
  EXPECT_GT(east.y(), 0.0);
}

TEST(ReferenceTrack, FromPyshoeRtklibAndTrajectoryCsv) {
  const auto mat = kShared / "pyshoe-vicon" / "2017-11-22-11-22-03.mat";
  const auto r = io::read_reference_track(mat);
  EXPECT_EQ(r.size(), r.p_m.size());
  EXPECT_GT(r.size(), 1000U);
  bool has_shoe = false;
  for (const auto& [k, v] : r.published_errors_m) has_shoe |= k == "trial_error_shoe" && v > 0.0;
  EXPECT_TRUE(has_shoe);
  const auto pos = io::read_reference_track(kRtk / "gnss_1730_sf.pos");
  const auto all = io::read_rtklib_pos(kRtk / "gnss_1730_sf.pos");
  std::size_t fixes = 0;
  for (const auto& e : all.epochs) fixes += e.q == 1;
  EXPECT_EQ(pos.size(), fixes);
  EXPECT_EQ(pos.sigma_m.size(), fixes);
  const auto csv = write_file("ref/track.csv", "t_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,0\n0.5,1,2,3,45\n");
  const auto t = io::read_reference_track(csv);
  ASSERT_EQ(t.size(), 2U);
  EXPECT_EQ(t.t_ns[1], 500'000'000);
  EXPECT_DOUBLE_EQ(t.p_m[1].y(), 2.0);
  EXPECT_DOUBLE_EQ(t.yaw_deg[1], 45.0);
  const auto bad = write_file("ref/bad.csv", "t_s,x_m,y_m\n0,0,0\n");
  EXPECT_EQ(catch_input([&] { io::read_reference_track(bad); }).field(), "z_m");
}

TEST(ImuConverterMag, TeslaFromUtAndGaussOnlyWithAFullTriad) {
  Layout l;
  l.channels = {{"acc_x_g", Unit::g}, {"mag_x_uT", Unit::uT}, {"mag_y_gauss", Unit::gauss}, {"mag_z_T", Unit::T}};
  nav::ImuConverter c(l, nav::FrontEnd{}, "mag");
  EXPECT_TRUE(c.has_mag());
  Frame f;
  f.value[0] = 1.0;
  f.value[1] = 20.0;
  f.value[2] = 0.3;
  f.value[3] = 4e-5;
  const auto s = c.convert(f);
  ASSERT_TRUE(s.m_b.has_value());
  EXPECT_DOUBLE_EQ(s.m_b->x(), 20e-6);
  EXPECT_DOUBLE_EQ(s.m_b->y(), 0.3e-4);
  EXPECT_DOUBLE_EQ(s.m_b->z(), 4e-5);
  Layout two;
  two.channels = {{"mag_x_uT", Unit::uT}, {"mag_y_uT", Unit::uT}};
  nav::ImuConverter c2(two, nav::FrontEnd{}, "mag2");
  EXPECT_FALSE(c2.has_mag());
  EXPECT_FALSE(c2.convert(f).m_b.has_value());
}

TEST(TimeAxisNudge, DuplicatesNudgedAndCountedBackwardsRefused) {
  TimeAxisOptions o;
  o.duplicates = TimeAxisOptions::Duplicates::nudge;
  TimeAxisCheck t("f", "t", o);
  EXPECT_EQ(t.push_value(0.000, 1e9, 1), 0);
  EXPECT_EQ(t.push_value(0.001, 1e9, 2), 1'000'000);
  EXPECT_EQ(t.push_value(0.001, 1e9, 3), 1'001'000);
  EXPECT_EQ(t.push_value(0.001, 1e9, 4), 1'002'000);
  EXPECT_EQ(t.push_value(0.002, 1e9, 5), 2'000'000);
  EXPECT_EQ(t.duplicates(), 2U);
  EXPECT_THROW(t.push_value(0.0015, 1e9, 6), InputError);
}

TEST(RtkImuWalk, MalformedRawLinesNameLineAndField) {
  const std::string ok1 = "-0.017,-0.007,1.011,0.038,-0.160,0.160,3326345\n";
  const std::string ok2 = "-0.017,-0.007,1.012,0.114,-0.122,0.153,3326351\n";
  const auto bad = write_file("rtk/bad.csv", "0.160,3326339\n" + ok1 + "-0.017,x,1.012,0.114,-0.122,0.153,3326357\n" + ok2);
  auto s = io::open_source("rtkimu:" + bad.string());
  Frame f;
  ASSERT_TRUE(s->next(f));
  const auto e = catch_input([&] { s->next(f); });
  EXPECT_EQ(e.line(), 3U);
  EXPECT_FALSE(e.field().empty());
  // A short line that is not the cut last line is an error, not dropped.
  const auto mid = write_file("rtk/mid.csv", ok1 + "-0.017,-0.007\n" + ok2 + ok2);
  auto m = io::open_source("rtkimu:" + mid.string());
  EXPECT_THROW(
      {
        while (m->next(f)) {
        }
      },
      InputError);
  // A cut last line is dropped: two complete rows delivered.
  const auto cut = write_file("rtk/cut.csv", ok1 + ok2 + "0.012,-0.042,1.009,");
  auto c = io::open_source("rtkimu:" + cut.string());
  std::size_t n = 0;
  while (c->next(f)) ++n;
  EXPECT_EQ(n, 2U);
  // Neither 7 nor 11 columns.
  const auto wide = write_file("rtk/wide.csv", "1,2,3\n1,2,3\n");
  EXPECT_THROW((void)io::open_source("rtkimu:" + wide.string()), InputError);
}
