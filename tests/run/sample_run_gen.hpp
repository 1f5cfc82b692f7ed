#pragma once
// Deterministic generator of the bundled recording data/sample-run.csv (docs/run.md): the 2007 test
// bed (10-bit ADC at 5 V, ADXL203 1.000 V/g, ADXRS150 12.5 mV/(deg/s), 0.165 s sampling) lying still
// for 2 x 50 calibration points and 3 s more, then a walk: +0.4 m/s^2 for 2 s, coast 3 s, -0.4 m/s^2
// for 2 s (4.0 m forward), a 90 deg clockwise turn at 30 deg/s, +0.4 m/s^2 for 1.5 s, -0.4 m/s^2
// for 1.5 s (0.9 m, now towards the initial right), still 2 s. Phases are rounded to whole samples
// (the turn is 18 samples = 2.97 s = 89.1 deg). Truth end point: x = 4.0 m, y = 0.9 m, heading
// 89.1 deg. Noise: Gaussian, 0.6 counts rms per channel (Box-Muller on splitmix64, so the bytes do
// not depend on the standard library's distributions). Counts are rounded and clamped to 0..1023.
//
// Regenerate: MEMSNAV_REGENERATE_SAMPLE_RUN=1 build/tests/memsnav_tests_run --gtest_filter='SampleRun.*'
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "memsnav/core/units.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/sim/rng.hpp"

namespace memsnav::testing {

struct SampleRunPhase {
  double duration_s;
  double accel_mps2;  // body x (forward)
  double rate_dps;    // clockwise positive
};

inline std::string generate_sample_run_csv() {
  constexpr double kDt = 0.165;
  constexpr std::int64_t kDtNs = 165'000'000;
  constexpr double kVpc = 5.0 / 1023.0;
  constexpr double kAccSf = 1.0;      // V/g
  constexpr double kGyroSf = 0.0125;  // V/(deg/s)
  const double zero_x = 2.512, zero_y = 2.488, zero_g = 2.507;  // V, within the datasheet spread
  const SampleRunPhase phases[] = {
      {100 * kDt + 3.0, 0.0, 0.0},  // 2 x 50 calibration points, then 3 s still
      {2.0, 0.4, 0.0},  {3.0, 0.0, 0.0}, {2.0, -0.4, 0.0}, {1.0, 0.0, 0.0},
      {3.0, 0.0, 30.0}, {1.0, 0.0, 0.0}, {1.5, 0.4, 0.0},  {1.5, -0.4, 0.0}, {2.0, 0.0, 0.0},
  };
  std::uint64_t state = sim::derive_seed(2007, 0);
  auto uniform = [&state] {
    state = sim::splitmix64(state);
    return (static_cast<double>(state >> 11) + 0.5) * 0x1.0p-53;
  };
  auto gauss = [&] {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * units::kPi * u2);
  };
  auto count = [](double v) {
    return static_cast<long long>(std::clamp(std::llround(v / kVpc), 0LL, 1023LL));
  };
  std::string out =
      "# memsnav-recording: 1\n"
      "# profile: testbed-2007\n"
      "# rate_hz: 6.0606\n"
      "# device: generator:tests/run/sample_run_gen.hpp (seed 2007)\n"
      "# adc_bits: 10\n"
      "# description: test bed still for 2 x 50 calibration points + 3 s, then 4.0 m forward, 90 deg clockwise "
      "turn (89.1 deg), 0.9 m forward; truth end x = 4.0 m, y = 0.9 m, heading 89.1 deg\n"
      "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n";
  std::int64_t t_ns = 0;
  char buf[40];
  for (const auto& ph : phases) {
    const auto n = static_cast<long long>(std::llround(ph.duration_s / kDt));
    for (long long i = 0; i < n; ++i) {
      const double vx = zero_x + kAccSf * units::mps2_to_g(ph.accel_mps2) + 0.6 * kVpc * gauss();
      const double vy = zero_y + 0.6 * kVpc * gauss();
      const double vg = zero_g + kGyroSf * ph.rate_dps + 0.6 * kVpc * gauss();
      out.append(buf, io::format_seconds(t_ns, buf));
      out += "," + std::to_string(count(vx)) + "," + std::to_string(count(vy)) + "," + std::to_string(count(vg)) + "\n";
      t_ns += kDtNs;
    }
  }
  return out;
}

}  // namespace memsnav::testing
