// The report's software validation (5.2.7) with hand-computed answers, plus the equations of 5.2.3-5.2.5
// checked one by one. Units chosen so the arithmetic is easy by hand:
//   vref = 10.23 V, 10 bits  -> 0.01 V per count;  accel 1 V/g -> 1 count = 0.01 g;
//   gyro 0.01 V/(deg/s)      -> 1 count = 1 deg/s;  bias = count 512 on every channel; 1 s intervals.
//   10 counts = 0.1 g = a0 = 0.980665 m/s^2. One interval at a0 from rest: dx = a0/2 = 0.4903325 m.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "memsnav/legacy/pipeline.hpp"

namespace {

using memsnav::legacy::Bias;
using memsnav::legacy::Integrator;
using memsnav::legacy::Params;
using memsnav::legacy::Result;

constexpr double a0 = 0.980665;  // 0.1 g, m/s^2
constexpr double kTol = 1e-12;

Params easy_params() {
  Params p;
  p.vref_V = 10.23;
  p.gyro_sf_V_per_dps = 0.01;
  return p;
}
Bias easy_bias(const Params& p) {
  const double b = 512.0 * p.volts_per_count();  // count 512 = zero input, exactly
  return Bias{b, b, b};
}

// Counts given as offsets from 512; times 0, 1, 2, ... s.
struct Trace {
  Result result;
  std::vector<double> dx, dy, G, X, Y;
};
Trace simulate(const std::vector<int>& ax, const std::vector<int>& ay, const std::vector<int>& g, Params p = easy_params(),
        std::vector<double> t_s = {}) {
  Integrator in(p, easy_bias(p));
  Trace r;
  for (std::size_t i = 0; i < ax.size(); ++i) {
    const double t = t_s.empty() ? static_cast<double>(i) : t_s[i];
    if (in.push(static_cast<std::int64_t>(std::llround(t * 1e9)), 512.0 + ax[i], 512.0 + ay[i], 512.0 + g[i])) {
      const auto& iv = in.last_interval();
      r.dx.push_back(iv.dx_m);
      r.dy.push_back(iv.dy_m);
      r.G.push_back(iv.G_deg);
      r.X.push_back(iv.X_m);
      r.Y.push_back(iv.Y_m);
    }
  }
  r.result = in.result();
  return r;
}

// ---- 5.2.7 "movement along each axis without rotation" -------------------------------------------

TEST(Validation527, ForwardAlongPlusX) {
  // +0.1 g for 1 s, -0.1 g for 1 s, rest: dx = a0/2, a0 - a0/2 = a0/2, 0 -> X = a0.
  const Trace r = simulate({10, -10, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0});
  ASSERT_EQ(r.dx.size(), 3u);
  EXPECT_NEAR(r.dx[0], 0.4903325, kTol);
  EXPECT_NEAR(r.dx[1], 0.4903325, kTol);
  EXPECT_NEAR(r.dx[2], 0.0, kTol);
  EXPECT_NEAR(r.X[0], 0.4903325, kTol);
  EXPECT_NEAR(r.result.x_m, 0.980665, kTol);
  EXPECT_NEAR(r.result.y_m, 0.0, kTol);
  EXPECT_NEAR(r.result.heading_deg, 0.0, kTol);
  EXPECT_EQ(r.result.samples, 4u);
}

TEST(Validation527, BackwardAlongMinusX) {
  const Trace r = simulate({-10, 10, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0});
  EXPECT_NEAR(r.dx[0], -0.4903325, kTol);
  EXPECT_NEAR(r.result.x_m, -0.980665, kTol);
  EXPECT_NEAR(r.result.y_m, 0.0, kTol);
}

TEST(Validation527, RightAlongPlusY) {
  const Trace r = simulate({0, 0, 0, 0}, {10, -10, 0, 0}, {0, 0, 0, 0});
  EXPECT_NEAR(r.dy[0], 0.4903325, kTol);
  EXPECT_NEAR(r.result.x_m, 0.0, kTol);
  EXPECT_NEAR(r.result.y_m, 0.980665, kTol);
}

TEST(Validation527, LeftAlongMinusY) {
  const Trace r = simulate({0, 0, 0, 0}, {-10, 10, 0, 0}, {0, 0, 0, 0});
  EXPECT_NEAR(r.result.x_m, 0.0, kTol);
  EXPECT_NEAR(r.result.y_m, -0.980665, kTol);
}

// The tangent pitfall of 5.2.7: tan^-1(dy/dx) alone maps (+,+) and (-,-) to the same angle; atan2 must
// put each diagonal body move in its own quadrant. Body (+-a0, +-a0) without rotation -> X, Y = +-a0.
TEST(Validation527, DiagonalMovesWithoutRotationLandInTheirQuadrant) {
  for (const int sx : {1, -1})
    for (const int sy : {1, -1}) {
      const Trace r = simulate({10 * sx, -10 * sx, 0}, {10 * sy, -10 * sy, 0}, {0, 0, 0});
      EXPECT_NEAR(r.result.x_m, sx * a0, kTol) << sx << "," << sy;
      EXPECT_NEAR(r.result.y_m, sy * a0, kTol) << sx << "," << sy;
    }
}

// ---- 5.2.7 "rotation then movement into each of the four quadrants" -------------------------------
// Interval 0 turns by R deg (R counts = R deg/s for 1 s) without moving (P = 0); intervals 1-2 move a0
// forward along body x, so theta = 0, Phi = R and (X, Y) = a0 (cos R, sin R). y is the initial right
// (clockwise positive, as the ADXRS150), so +30 deg is forward-right.
struct QuadrantCase {
  int R_deg;
  double X, Y;  // hand: a0*cos(R), a0*sin(R)
};
class RotateThenMove : public ::testing::TestWithParam<QuadrantCase> {};

TEST_P(RotateThenMove, EndsInTheRightQuadrant) {
  const QuadrantCase c = GetParam();
  const Trace r = simulate({0, 10, -10, 0}, {0, 0, 0, 0}, {c.R_deg, 0, 0, 0});
  EXPECT_NEAR(r.G[0], c.R_deg, kTol);
  EXPECT_NEAR(r.X[0], 0.0, kTol);  // the turn itself does not move the unit
  EXPECT_NEAR(r.result.heading_deg, c.R_deg, kTol);
  EXPECT_NEAR(r.result.x_m, c.X, 1e-12);
  EXPECT_NEAR(r.result.y_m, c.Y, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Validation527, RotateThenMove,
                         ::testing::Values(
                             // a0*cos30 = 0.980665*0.8660254038 = 0.8492808026; a0*sin30 = 0.4903325
                             QuadrantCase{30, 0.8492808026022665, 0.4903325},      // quadrant I  (+,+)
                             QuadrantCase{120, -0.4903325, 0.8492808026022665},    // quadrant II (-,+)
                             QuadrantCase{-120, -0.4903325, -0.8492808026022665},  // quadrant III (-,-)
                             QuadrantCase{-30, 0.8492808026022665, -0.4903325}));  // quadrant IV (+,-)

// Rotation then a diagonal body move: body (a0, a0) -> theta = 45 deg, P = a0*sqrt(2); after a 30 deg
// turn Phi = 75 deg: X = a0*sqrt2*cos75 = 0.3589483026, Y = a0*sqrt2*sin75 = 1.3396133026.
TEST(Validation527, RotationThenDiagonalMoveAddsThetaAndG) {
  const Trace r = simulate({0, 10, -10, 0}, {0, 10, -10, 0}, {30, 0, 0, 0});
  EXPECT_NEAR(r.result.x_m, 0.3589483026022665, 1e-12);
  EXPECT_NEAR(r.result.y_m, 1.3396133026022665, 1e-12);
}

// ---- 5.2.7 "rotated and then accelerated back and forth along the axis" ---------------------------
// Turn 90 deg, then +a0, -a0, -a0, +a0 along body x: dx = +a0/2, +a0/2, -a0/2, -a0/2 (v: a0, 0, -a0, 0).
// Every step lies along Phi = 90 deg (dx > 0) or 270 deg (dx < 0): the unit goes a0 to the right and back.
TEST(Validation527, RotationThenBackAndForth) {
  const Trace r = simulate({0, 10, -10, -10, 10, 0}, {0, 0, 0, 0, 0, 0}, {90, 0, 0, 0, 0, 0});
  ASSERT_EQ(r.Y.size(), 5u);
  const double Y_hand[] = {0.0, 0.4903325, 0.980665, 0.4903325, 0.0};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.Y[i], Y_hand[i], 1e-12) << i;
    EXPECT_NEAR(r.X[i], 0.0, 1e-12) << i;
    EXPECT_NEAR(r.G[i], 90.0, kTol) << i;
  }
  EXPECT_NEAR(r.dx[3], -0.4903325, kTol);
  EXPECT_NEAR(r.result.x_m, 0.0, 1e-12);
  EXPECT_NEAR(r.result.y_m, 0.0, 1e-12);
}

// ---- the equations one by one -----------------------------------------------------------------

// Order of operations (docs/pipeline.md): G += rate_i*dt_i first, then Phi_i = theta_i + G. One interval
// turning 90 deg while moving a0/2 forward therefore lands on +Y (right), not +X.
TEST(Equations, GIsUpdatedBeforePhi) {
  const Trace r = simulate({10, 0}, {0, 0}, {90, 0});
  EXPECT_NEAR(r.result.heading_deg, 90.0, kTol);
  EXPECT_NEAR(r.result.x_m, 0.0, 1e-12);
  EXPECT_NEAR(r.result.y_m, 0.4903325, 1e-12);
}

// Interval i uses sample i and dt = t[i+1] - t[i]: t = 0, 0.5, 2 s, a = a0 only in sample 0.
// dx0 = a0*0.5^2/2 = 0.122583125, v = a0*0.5 = 0.4903325; dx1 = 0.4903325*1.5 = 0.73549875; X = 0.858081875.
TEST(Equations, IntervalUsesSampleIAndNextTime) {
  const Trace r = simulate({10, 0, 0}, {0, 0, 0}, {0, 0, 0}, easy_params(), {0.0, 0.5, 2.0});
  EXPECT_NEAR(r.dx[0], 0.122583125, kTol);
  EXPECT_NEAR(r.dx[1], 0.73549875, kTol);
  EXPECT_NEAR(r.result.x_m, 0.858081875, kTol);
}

// The report's own constants: v = counts*5/1023, 1.000 V/g, 12.5 mV/(deg/s). 20 counts above a bias at
// count 512: a = 20*5/1023*9.80665 = 0.9586168132942325 m/s^2; 8 gyro counts = 8*5/1023/0.0125 =
// 3.1280547409579667 deg/s.
TEST(Equations, ReportDefaults) {
  const Params p;  // defaults
  EXPECT_NEAR(p.volts_per_count(), 0.0048876, 1e-7);  // the report's .0048876
  const double b = 512.0 * 5.0 / 1023.0;
  Integrator in(p, Bias{b, b, b});
  const auto s = in.convert(532, 512, 520);
  EXPECT_NEAR(s.acc_x_cal_V, 20.0 * 5.0 / 1023.0, 1e-15);
  EXPECT_NEAR(s.acc_x_mps2, 0.9586168132942325, 1e-13);
  EXPECT_NEAR(s.acc_y_mps2, 0.0, 1e-15);
  EXPECT_NEAR(s.rate_dps, 3.1280547409579667, 1e-12);
  // Two samples 1 s apart: X = a/2, G = rate*1 s.
  in.push(0, 532, 512, 520);
  in.push(1'000'000'000, 512, 512, 512);
  EXPECT_NEAR(in.result().x_m * std::cos(0.0), 0.9586168132942325 / 2 * std::cos(3.1280547409579667 * std::numbers::pi / 180),
              1e-12);
  EXPECT_NEAR(in.result().y_m, 0.9586168132942325 / 2 * std::sin(3.1280547409579667 * std::numbers::pi / 180), 1e-12);
  EXPECT_NEAR(in.result().heading_deg, 3.1280547409579667, 1e-12);
}

// --threshold A zeroes |a| < A: 1 count = 0.0980665 m/s^2 < 0.15 is dropped, 10 counts are kept.
TEST(Equations, ThresholdZeroesSmallAccelerations) {
  Params p = easy_params();
  EXPECT_NEAR(simulate({1, 0}, {1, 0}, {0, 0}, p).result.x_m, 0.0980665 / 2, kTol);
  p.threshold_mps2 = 0.15;
  const Trace small = simulate({1, 0}, {-1, 0}, {0, 0}, p);
  EXPECT_EQ(small.result.x_m, 0.0);
  EXPECT_EQ(small.result.y_m, 0.0);
  EXPECT_NEAR(simulate({10, 0}, {0, 0}, {0, 0}, p).result.x_m, 0.4903325, kTol);
  // The gyro has no threshold: 1 deg/s still turns.
  EXPECT_NEAR(simulate({0, 0}, {0, 0}, {1, 0}, p).result.heading_deg, 1.0, kTol);
}

// Velocity is kept between intervals (report 5.2.6): after one push at a0, constant velocity continues.
TEST(Equations, VelocityPersists) {
  const Trace r = simulate({10, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0});
  EXPECT_NEAR(r.dx[1], a0, kTol);
  EXPECT_NEAR(r.dx[2], a0, kTol);
  EXPECT_NEAR(r.result.x_m, 0.4903325 + 2 * a0, kTol);
}

TEST(Equations, ProcessMatchesIntegratorAndChecksLengths) {
  const Params p = easy_params();
  const std::vector<std::int64_t> t{0, 1'000'000'000, 2'000'000'000};
  const std::vector<double> ax{522, 502, 512}, ay{512, 512, 512}, g{542, 512, 512};
  const Result r = memsnav::legacy::process(p, easy_bias(p), t, ax, ay, g);
  EXPECT_EQ(r.samples, 3u);
  EXPECT_NEAR(r.heading_deg, 30.0, kTol);
  EXPECT_NEAR(r.x_m, a0 * std::cos(std::numbers::pi / 6), 1e-12);
  const std::vector<double> shorter{512, 512};
  EXPECT_THROW(memsnav::legacy::process(p, easy_bias(p), t, shorter, ay, g), std::invalid_argument);
}

TEST(Equations, RejectsNonIncreasingTimeAndBadParams) {
  const Params p = easy_params();
  Integrator in(p, easy_bias(p));
  in.push(5, 512, 512, 512);
  EXPECT_THROW(in.push(5, 512, 512, 512), std::invalid_argument);
  EXPECT_THROW(in.push(4, 512, 512, 512), std::invalid_argument);
  Params bad = p;
  bad.gyro_sf_V_per_dps = 0.0;
  EXPECT_THROW(Integrator(bad, Bias{}), std::invalid_argument);
  bad = p;
  bad.adc_bits = 0;
  EXPECT_THROW(Integrator(bad, Bias{}), std::invalid_argument);
  EXPECT_THROW(Integrator(p, Bias{NAN, 0, 0}), std::invalid_argument);
}

TEST(Equations, BiasFromFirstSamples) {
  const Params p;  // 5 V / 1023
  const std::vector<double> ax{510, 514, 700}, ay{500, 500, 0}, g{511, 512, 1023};
  const Bias b = memsnav::legacy::bias_from_first(2, p, ax, ay, g);
  EXPECT_NEAR(b.acc_x_V, 512.0 * 5 / 1023, 1e-15);
  EXPECT_NEAR(b.acc_y_V, 500.0 * 5 / 1023, 1e-15);
  EXPECT_NEAR(b.gyro_V, 511.5 * 5 / 1023, 1e-15);
  EXPECT_THROW(memsnav::legacy::bias_from_first(0, p, ax, ay, g), std::invalid_argument);
  EXPECT_THROW(memsnav::legacy::bias_from_first(4, p, ax, ay, g), std::invalid_argument);
}

}  // namespace
