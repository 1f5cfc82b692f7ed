// Navigators "ins" and "zupt-ins": the seam contract (factory, alignment, NavState, events), a
// stop-and-go walk with known answer, and the measured figures of the ONE default configuration on
// real foot-mounted recordings (docs/nav_ins.md): x-io NGIMU short walk return-to-start, PyShoe VICON
// mean 2-D ARMSE. The thresholds are the measured figures plus a small margin.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "memsnav/io/formats/pyshoe_mat.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/ins_navigator.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/core/units.hpp"
#include "nav_test_util.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
using memsnav::test::imu_sample;

using memsnav::units::kStandardGravity;

// Every sample of a source through a navigator; positions per sample.
std::vector<Eigen::Vector3d> navigate(const std::string& spec, nav::Navigator& n, double* stance = nullptr) {
  auto src = io::open_source(spec);
  const nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, spec);
  n.reset(nav::NavInit{});
  Frame f;
  nav::ImuSample s;
  std::vector<Eigen::Vector3d> p;
  std::size_t still = 0;
  while (src->next(f)) {
    conv.convert(f, s);
    n.push(s);
    const auto st = n.state();
    p.push_back(st.p_nb_n);
    still += st.still ? 1U : 0U;
  }
  if (stance) *stance = static_cast<double>(still) / static_cast<double>(p.size());
  return p;
}

// PyShoe's 2-D ARMSE (pyshoe-vicon/SOURCE.txt; pyshoe's align_plots and compute_error): start offsets
// removed, the estimate turned about z so that its position at the first point where the ESTIMATE is
// 0.8 m or more from its start points the same way as the ground truth's position at that sample, then
// the mean over samples of sqrt(mean over x, y of the squared error). (An independent copy of
// nav::armse_2d, which evaluate uses.)
double pyshoe_armse(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt) {
  const std::size_t n = std::min(est.size(), gt.size());
  std::size_t k = 0;
  while (k < n && (est[k] - est[0]).head<2>().norm() < 0.8) ++k;
  // A track that never gets 0.8 m from its start is not turned (pyshoe turns it at sample 300; one
  // trial here, 2018-02-09-11-16-53, a foot lifted in place: docs/nav_ins.md).
  double angle = 0.0;
  if (k < n) {
    const Eigen::Vector2d e_k = (est[k] - est[0]).head<2>(), g_k = (gt[k] - gt[0]).head<2>();
    angle = std::atan2(g_k.y(), g_k.x()) - std::atan2(e_k.y(), e_k.x());
  }
  const Eigen::Rotation2Dd R(angle);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = R * Eigen::Vector2d((est[i] - est[0]).head<2>()) - (gt[i] - gt[0]).head<2>();
    sum += std::sqrt(0.5 * d.squaredNorm());
  }
  return sum / static_cast<double>(n);
}

const fs::path kData = MEMSNAV_SHARED_DATA_DIR;

}  // namespace

TEST(InsNavigator, FactoryNamesAxesAndBadDetector) {
  for (const char* name : {"ins", "zupt-ins"}) {
    const auto n = nav::make_navigator(name, nav::NavConfig{});
    ASSERT_NE(n, nullptr) << name;
    EXPECT_EQ(n->name(), name);
    EXPECT_EQ(n->required_axes(), nav::kImuAxes);
    EXPECT_TRUE(n->recalibrate());
  }
  nav::NavConfig bad;
  bad.detector.kind = "nosuch";
  EXPECT_THROW(nav::make_navigator("zupt-ins", bad), std::invalid_argument);
}

TEST(InsNavigator, AlignsThenHoldsStillAndReportsTheDetector) {
  // Tilted unit at rest for 3 s with a gyro bias: roll/pitch from gravity, bias from the window (asked
  // for: the foot-mounted default starts from 0, next test); the ZUPT filter stays within a millimetre
  // and every sample after alignment is still.
  nav::NavConfig window_bias;
  window_bias.align_gyro_bias = "window";
  nav::InsNavigator n(window_bias, nav::InsNavigator::Mode::zupt);
  const Eigen::Quaterniond q = nav::ins::quaternion_from_euler(0.1, -0.2, 0.0);
  const Eigen::Vector3d f_b = -(q.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity));
  const Eigen::Vector3d bias(0.01, -0.005, 0.002);
  std::size_t still = 0, total = 0;
  for (int k = 0; k < 600; ++k) {
    n.push(imu_sample(k * 5'000'000LL, bias, f_b));
    if (n.aligned()) {
      ++total;
      still += n.state().still ? 1U : 0U;
    }
  }
  ASSERT_TRUE(n.aligned());
  EXPECT_NEAR(n.alignment().roll, 0.1, 1e-9);
  EXPECT_NEAR(n.alignment().pitch, -0.2, 1e-9);
  const auto st = n.state();
  EXPECT_LT(st.p_nb_n.norm(), 1e-3);
  EXPECT_NEAR(st.psi_nb, 0.0, 1e-6);
  ASSERT_TRUE(st.q_nb.has_value());
  ASSERT_TRUE(st.P.has_value());
  EXPECT_EQ(st.P->rows(), 15);
  ASSERT_TRUE(st.zv_statistic.has_value());
  EXPECT_LT(*st.zv_statistic, *st.zv_threshold);
  EXPECT_GE(still + 10, total);  // all but the detector's first window
  EXPECT_LT((n.ins_state().b_g - bias).norm(), 1e-6);
  EXPECT_EQ(st.samples, 600U);
  EXPECT_THROW(n.push(imu_sample(599 * 5'000'000LL, bias, f_b)), std::invalid_argument);
}

TEST(InsNavigator, InitialGyroBiasFollowsTheMethodAndTheConfiguration) {
  // zupt-ins by default: b_g starts at 0 with sigma 1e-4 rad/s (a person standing sways; the window mean
  // is not a bias); ins by default and zupt-ins with "window": the window's mean rate.
  const Eigen::Vector3d bias(0.01, -0.005, 0.002);
  const Eigen::Vector3d f_b(0.0, 0.0, -kStandardGravity);
  const auto run = [&](const nav::NavConfig& c, nav::InsNavigator::Mode m) {
    nav::InsNavigator n(c, m);
    for (int k = 0; k < 120; ++k) n.push(imu_sample(k * 5'000'000LL, bias, f_b));
    EXPECT_TRUE(n.aligned());
    return n.ins_state();
  };
  const auto foot = run(nav::NavConfig{}, nav::InsNavigator::Mode::zupt);
  EXPECT_LT(foot.b_g.norm(), 1e-5);
  EXPECT_NEAR(std::sqrt(foot.P(nav::ins::kGyroBias, nav::ins::kGyroBias)), 1e-4, 1e-5);
  EXPECT_LT((run(nav::NavConfig{}, nav::InsNavigator::Mode::free).b_g - bias).norm(), 1e-9);
  nav::NavConfig c;
  c.align_gyro_bias = "window";
  c.gyro_bias_sigma_radps = 2e-3;
  const auto win = run(c, nav::InsNavigator::Mode::zupt);
  EXPECT_LT((win.b_g - bias).norm(), 1e-6);
  EXPECT_GT(std::sqrt(win.P(nav::ins::kGyroBias, nav::ins::kGyroBias)), 1e-3);
  c.align_gyro_bias = "zero";
  EXPECT_LT(run(c, nav::InsNavigator::Mode::free).b_g.norm(), 1e-5);
  c.align_gyro_bias = "mean";
  EXPECT_THROW(nav::InsNavigator(c, nav::InsNavigator::Mode::zupt), std::invalid_argument);
}

TEST(InsNavigator, StopAndGoWalkEndsNearItsTrueEnd) {
  // 10 strides of 0.6 m along x: 0.5 s still, 0.6 s with a_n(t) = A sin(2 pi t / T) (velocity back to 0)
  // while the foot pitches,
  // A chosen so each stride is 0.6 m. With ZUPTs the end is within a few cm of 6 m; free INS with the
  // same noisy data is not held.
  const double T = 0.6, A = 0.6 * 2.0 * std::numbers::pi / (T * T);
  std::vector<nav::ImuSample> v;
  std::int64_t k = 0;
  std::uint64_t state = 12345;
  const auto noise = [&state] {  // small deterministic noise (LCG), m/s^2 or rad/s scale 1
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 2.0;
  };
  for (int stride = 0; stride < 11; ++stride) {
    for (int i = 0; i < 100; ++i, ++k) v.push_back(imu_sample(k * 5'000'000LL, 1e-3 * Eigen::Vector3d(noise(), noise(), noise()), Eigen::Vector3d(0.02 * noise(), 0.02 * noise(), -kStandardGravity)));
    if (stride == 10) break;
    for (int i = 1; i <= 120; ++i, ++k) {
      // The foot pitches up and back: pitch rate W sin, pitch W T/(2 pi) (1 - cos) (0.57 rad at most).
      const double ph = 2.0 * std::numbers::pi * i / 120.0, W = 3.0;
      const double a = A * std::sin(ph), pitch = W * T / (2.0 * std::numbers::pi) * (1.0 - std::cos(ph));
      const Eigen::Vector3d f_b = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).inverse() *
                                  Eigen::Vector3d(a, 0.0, -kStandardGravity);
      v.push_back(imu_sample(k * 5'000'000LL, Eigen::Vector3d(0.0, W * std::sin(ph), 0.0) + 1e-3 * Eigen::Vector3d(noise(), noise(), noise()),
                      f_b + 0.02 * Eigen::Vector3d(noise(), noise(), 0.0)));
    }
  }
  nav::InsNavigator z(nav::NavConfig{}, nav::InsNavigator::Mode::zupt);
  for (const auto& s : v) z.push(s);
  const auto st = z.state();
  EXPECT_NEAR(st.p_nb_n.x(), 6.0, 0.1);
  EXPECT_NEAR(st.p_nb_n.y(), 0.0, 0.05);
  EXPECT_LT(st.v_nb_n.norm(), 0.01);
  EXPECT_GT(z.zupt_count(), 800U);
  // recalibrate(): the bias covariance is reopened at the next still sample.
  const double before = z.ins_state().P(nav::ins::kGyroBias, nav::ins::kGyroBias);
  z.recalibrate();
  z.push(imu_sample(k * 5'000'000LL + 5'000'000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kStandardGravity)));
  EXPECT_GT(z.ins_state().P(nav::ins::kGyroBias, nav::ins::kGyroBias), before);
  // External still events drive ZUPTs in the free INS.
  nav::InsNavigator f(nav::NavConfig{}, nav::InsNavigator::Mode::free);
  f.reset(nav::NavInit{});
  for (const auto& s : v) f.push(s);
  EXPECT_EQ(f.zupt_count(), 0U);
  f.still_start(v.back().t_ns);
  f.push(imu_sample(v.back().t_ns + 5'000'000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kStandardGravity)));
  EXPECT_EQ(f.zupt_count(), 1U);
  EXPECT_TRUE(f.state().still);
}

TEST(InsNavigatorData, XioShortWalkReturnToStart) {
  // Measured with the default configuration (docs/nav_ins.md): 0.309 m 3-D, 0.041 m horizontal on the
  // ~25 m loop (the target is 0.05 m; the publisher's offline result 0.082 m); the rest is height.
  const fs::path f = kData / "xio-ngimu-loop" / "short_walk.csv";
  ASSERT_TRUE(fs::exists(f)) << f;
  const auto n = nav::make_navigator("zupt-ins", nav::NavConfig{});
  double stance = 0.0;
  const auto p = navigate("xio:" + f.string(), *n, &stance);
  double path = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) path += (p[i] - p[i - 1]).head<2>().norm();
  const double err = (p.back() - p.front()).norm();
  RecordProperty("return_to_start_m", std::to_string(err));
  EXPECT_GT(path, 22.0);
  EXPECT_LT(path, 28.0);
  EXPECT_GT(stance, 0.3);
  EXPECT_LT(stance, 0.8);
  EXPECT_LT(err, 0.33) << "return-to-start " << err << " m over " << path << " m";
  EXPECT_LT((p.back() - p.front()).head<2>().norm(), 0.06);
}

TEST(InsNavigatorData, PyShoeViconMeanArmse) {
  // The 28 trials with the single default configuration: measured mean 2-D ARMSE 0.0801 m, the same as
  // memsnav evaluate (the publisher's filter with a per-trial tuned threshold: 0.0557 m).
  const fs::path dir = kData / "pyshoe-vicon";
  ASSERT_TRUE(fs::exists(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".mat") files.push_back(e.path());
  ASSERT_EQ(files.size(), 28U);
  double sum = 0.0, worst = 0.0;
  for (const auto& f : files) {
    const auto n = nav::make_navigator("zupt-ins", nav::NavConfig{});
    const auto p = navigate("pyshoe:" + f.string(), *n);
    const auto gt = io::read_pyshoe_mat(f, false).gt_m;
    ASSERT_EQ(gt.size(), p.size()) << f;
    const double a = pyshoe_armse(p, gt);
    sum += a;
    worst = std::max(worst, a);
  }
  const double mean = sum / static_cast<double>(files.size());
  RecordProperty("mean_armse_m", std::to_string(mean));
  EXPECT_LT(mean, 0.083) << "mean 2-D ARMSE " << mean << " m, worst trial " << worst << " m";
}

TEST(InsNavigatorData, PyShoePublisherStanceLabelsGiveThePublishersFigure) {
  // The apples-to-apples check of filter and metric: the publisher's own per-trial stance labels
  // (zv_shoe_opt) fed as still events to zupt-ins' filter (the "ins" navigator with zupt-ins' initial
  // gyro bias) give the publisher's mean (0.0557 m with its 9-state filter): measured 0.0569 m. What
  // the default configuration loses beyond that is the detector (docs/nav_ins.md).
  const fs::path dir = kData / "pyshoe-vicon";
  ASSERT_TRUE(fs::exists(dir)) << dir;
  nav::NavConfig c;
  c.align_gyro_bias = "zero";
  c.gyro_bias_sigma_radps = 1e-4;
  double sum = 0.0, published = 0.0;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".mat") continue;
    const auto trial = io::read_pyshoe_mat(e.path(), false);
    ASSERT_EQ(trial.zv_shoe_opt.size(), trial.gt_m.size()) << e.path();
    ASSERT_FALSE(trial.trial_error_m.empty());
    auto src = io::open_source("pyshoe:" + e.path().string());
    const nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, e.path().string());
    nav::InsNavigator n(c, nav::InsNavigator::Mode::free);
    n.reset(nav::NavInit{});
    Frame f;
    nav::ImuSample s;
    std::vector<Eigen::Vector3d> p;
    bool still = false;
    while (src->next(f)) {
      conv.convert(f, s);
      const bool label = trial.zv_shoe_opt[p.size()];
      if (label && !still) n.still_start(s.t_ns);
      if (!label && still) n.still_end(s.t_ns);
      still = label;
      n.push(s);
      p.push_back(n.state().p_nb_n);
    }
    ASSERT_EQ(p.size(), trial.gt_m.size());
    sum += pyshoe_armse(p, trial.gt_m);
    published += trial.trial_error_m.front().second;
    ++files;
  }
  ASSERT_EQ(files, 28U);
  const double mean = sum / static_cast<double>(files), pub = published / static_cast<double>(files);
  RecordProperty("mean_armse_labels_m", std::to_string(mean));
  EXPECT_NEAR(pub, 0.0557, 0.0001);
  EXPECT_LT(mean, 0.059) << "with the publisher's labels: mean 2-D ARMSE " << mean << " m (publisher " << pub << " m)";
}
