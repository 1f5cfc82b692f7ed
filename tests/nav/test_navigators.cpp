// The navigator seam: factory, the planar strapdown on motions with known answers, the legacy navigator
// against the report's pipeline bit for bit on the golden recording.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <string>

#include "memsnav/core/units.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/nav/legacy_navigator.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/planar_navigator.hpp"
#include "nav_test_util.hpp"

using namespace memsnav;

namespace {
using memsnav::test::planar_sample;

using memsnav::units::kPi;

std::unique_ptr<nav::Navigator> planar() { return nav::make_navigator("planar", nav::NavConfig{}); }

}  // namespace

TEST(NavigatorFactory, NamesDescriptionsAndUnknown) {
  const auto names = nav::navigator_names();
  ASSERT_GE(names.size(), 2U);
  EXPECT_EQ(names[0], "legacy");
  EXPECT_EQ(names[1], "planar");
  std::set<std::string> seen;
  for (const auto& i : nav::navigators()) {
    EXPECT_FALSE(i.description.empty()) << i.name;
    EXPECT_TRUE(seen.insert(i.name).second) << "duplicate " << i.name;
    const auto n = nav::make_navigator(i.name, nav::NavConfig{});
    ASSERT_NE(n, nullptr) << i.name;
    EXPECT_EQ(n->name(), i.name);
    EXPECT_EQ(n->required_axes() & nav::kPlanarAxes, nav::kPlanarAxes);
  }
  EXPECT_EQ(nav::make_navigator("nosuch", nav::NavConfig{}), nullptr);
  EXPECT_EQ(nav::navigator_list().rfind("legacy, planar", 0), 0U);  // the first two; later ones follow
  EXPECT_TRUE(nav::make_navigator("legacy", nav::NavConfig{})->needs_counts());
  EXPECT_FALSE(planar()->needs_counts());
}

TEST(PlanarNavigator, StraightLineUnderConstantAcceleration) {
  // a = 0.5 m/s^2 forward for 4 s at 10 ms: the trapezoidal rule is exact for constant a,
  // x = a t^2 / 2 = 4 m, v = 2 m/s, y = 0, heading 0.
  auto n = planar();
  n->reset(nav::NavInit{});
  for (int i = 0; i <= 400; ++i) n->push(planar_sample(i * 10'000'000LL, 0.5, 0.0, 0.0));
  const auto st = n->state();
  EXPECT_NEAR(st.p_nb_n.x(), 4.0, 1e-9);
  EXPECT_NEAR(st.v_nb_n.x(), 2.0, 1e-12);
  EXPECT_EQ(st.p_nb_n.y(), 0.0);
  EXPECT_EQ(st.psi_nb, 0.0);
  EXPECT_EQ(st.samples, 401U);
  EXPECT_EQ(st.t_ns, 4'000'000'000LL);
}

TEST(PlanarNavigator, RotationThenForwardGoesToTheRight) {
  // 90 deg clockwise at 45 deg/s (2 s), then forward: with y to the right (FRD, clockwise heading),
  // the unit moves along +y.
  auto n = planar();
  n->reset(nav::NavInit{});
  const double r = units::deg_to_rad(45.0);
  std::int64_t t = 0;
  for (int i = 0; i <= 200; ++i, t += 10'000'000) n->push(planar_sample(t, 0.0, 0.0, r));
  n->push(planar_sample(t, 0.0, 0.0, 0.0));  // rate steps to 0: trapezoid adds half a step of rate
  t += 10'000'000;
  EXPECT_NEAR(n->state().psi_nb, kPi / 2.0 + 0.5 * r * 0.01, 1e-12);
  EXPECT_NEAR(n->heading_deg(), 90.0 + 0.5 * 45.0 * 0.01, 1e-9);
  EXPECT_EQ(n->state().p_nb_n.norm(), 0.0);
  const double psi = n->state().psi_nb;
  for (int i = 0; i < 100; ++i, t += 10'000'000) n->push(planar_sample(t, 1.0, 0.0, 0.0));
  const auto st = n->state();
  EXPECT_GT(st.p_nb_n.y(), 0.4);
  EXPECT_NEAR(st.p_nb_n.x() / st.p_nb_n.y(), std::cos(psi) / std::sin(psi), 1e-9);
}

TEST(PlanarNavigator, StillPeriodHoldsVelocityAtZeroAndResetStartsFromInit) {
  auto n = planar();
  nav::NavInit init;
  init.p_nb_n = Eigen::Vector3d(1.0, 2.0, 0.0);
  init.psi_nb = kPi;  // facing back along -x
  n->reset(init);
  for (int i = 0; i <= 100; ++i) n->push(planar_sample(i * 10'000'000LL, 1.0, 0.0, 0.0));
  auto st = n->state();
  EXPECT_NEAR(st.p_nb_n.x(), 1.0 - 0.5, 1e-9);  // x = 1 - a t^2 / 2 with t = 1 s
  EXPECT_NEAR(st.p_nb_n.y(), 2.0, 1e-9);
  n->still_start(st.t_ns);
  EXPECT_TRUE(n->state().still);
  EXPECT_EQ(n->state().v_nb_n.norm(), 0.0);
  const Eigen::Vector3d held = n->state().p_nb_n;
  for (int i = 101; i <= 150; ++i) n->push(planar_sample(i * 10'000'000LL, 0.01, 0.0, 0.0));  // noise while still
  EXPECT_EQ(n->state().p_nb_n, held);
  n->still_end(0);
  EXPECT_FALSE(n->state().still);
  EXPECT_FALSE(n->recalibrate());  // the run's calibration does it
  EXPECT_THROW(n->push(planar_sample(0, 0, 0, 0)), std::invalid_argument);  // time going back
}

TEST(LegacyNavigator, EqualsThePipelineBitForBitOnTheGoldenData) {
  const std::filesystem::path dir = std::filesystem::path(MEMSNAV_SOURCE_DIR) / "tests/legacy/data/golden";
  const legacy::Bias bias = io::read_cal_file(dir / "cal.txt");
  for (const double threshold : {0.0, 0.15}) {
    legacy::Params p;
    p.threshold_mps2 = threshold;
    nav::NavConfig cfg;
    cfg.front_end = nav::front_end(p);
    cfg.threshold_mps2 = threshold;
    auto n = nav::make_navigator("legacy", cfg);
    nav::NavInit init;
    init.calibration = nav::calibration_from(bias);
    n->reset(init);
    const Layout l{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
    nav::ImuConverter conv(l, cfg.front_end, dir.string());
    conv.set_calibration(init.calibration);
    legacy::Integrator ref(p, bias);
    io::LegacyFolderReader rd(dir);
    io::LegacySample s;
    std::size_t k = 0;
    while (rd.next(s)) {
      Frame f;
      f.t_ns = s.t_ns;
      f.value[0] = static_cast<double>(s.acc_x_counts);
      f.value[1] = static_cast<double>(s.acc_y_counts);
      f.value[2] = static_cast<double>(s.gyro_counts);
      n->push(conv.convert(f));
      ref.push(s.t_ns, f.value[0], f.value[1], f.value[2]);
      const auto st = n->state();
      ASSERT_EQ(st.p_nb_n.x(), ref.result().x_m) << "sample " << k;
      ASSERT_EQ(st.p_nb_n.y(), ref.result().y_m) << "sample " << k;
      ASSERT_EQ(n->heading_deg(), ref.result().heading_deg) << "sample " << k;
      ++k;
    }
    EXPECT_EQ(k, 60U);
    EXPECT_EQ(n->state().samples, 60U);
    // And the independent Python value of docs/pipeline.md (float seconds: 15th digit).
    if (threshold == 0.0) {
      EXPECT_NEAR(n->state().p_nb_n.x(), 4.319301804467129, 1e-12);
    }
  }
}

TEST(LegacyNavigator, ResetAtAnotherPoseComposesTheSegment) {
  nav::NavConfig cfg;
  auto n = nav::make_navigator("legacy", cfg);
  auto ref = nav::make_navigator("legacy", cfg);
  nav::NavInit init;
  init.p_nb_n = Eigen::Vector3d(1.0, -1.0, 0.0);
  init.psi_nb = kPi / 2.0;
  n->reset(init);
  ref->reset(nav::NavInit{});
  for (int i = 0; i < 10; ++i) {
    nav::ImuSample s = planar_sample(i * 165'000'000LL, 0, 0, 0);
    s.acc_counts = Eigen::Vector3d(10.0, 0.0, 0.0);  // 10 counts forward (zero calibration)
    s.gyro_counts = Eigen::Vector3d(0.0, 0.0, 0.0);
    n->push(s);
    ref->push(s);
  }
  const auto a = n->state(), b = ref->state();
  EXPECT_GT(b.p_nb_n.x(), 0.1);
  // Forward at heading 90 deg clockwise = +y in n.
  EXPECT_NEAR(a.p_nb_n.x(), 1.0, 1e-12);
  EXPECT_NEAR(a.p_nb_n.y(), -1.0 + b.p_nb_n.x(), 1e-12);
  EXPECT_NEAR(n->heading_deg(), 90.0, 1e-12);
  nav::ImuSample no_counts = planar_sample(10 * 165'000'000LL, 1, 0, 0);
  EXPECT_THROW(n->push(no_counts), std::invalid_argument);
}
