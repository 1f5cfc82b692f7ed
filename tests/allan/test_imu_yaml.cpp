// imu.yaml labels every value with the axis and the estimate it came from, with its 1 sigma, and flags a
// value the data barely supports (a sum-fit K where no region of the curve has the +1/2 slope).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "memsnav/io/allan_io.hpp"
#include "scratch.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string line_of(const std::string& text, const std::string& key) {
  const auto p = text.find("\n" + key + ":");
  if (p == std::string::npos) return {};
  return text.substr(p + 1, text.find('\n', p + 1) - p - 1);
}

TEST(ImuYaml, EachValueSaysWhereItCameFromAndFlagsWeakOnes) {
  memsnav::io::AllanRun run;
  run.file = "synthetic.csv";
  run.rate_hz = 100.0;
  memsnav::io::AllanChannelResult g;
  g.name = "gyro_z_radps";
  g.unit = {"rad/s", "gyro", 1.0};
  g.fit.sum_n = 2e-4;       // sum fit with its 1 sigma, and a -1/2 region: supported
  g.fit.sum_n_sd = 1e-6;
  g.fit.n.valid = true;
  g.fit.n.value = 2.1e-4;
  g.fit.n.tau_s = 1.0;
  g.fit.sum_k = 3e-6;       // sum fit only, no +1/2 region: written and flagged
  g.fit.sum_k_sd = 1e-6;
  memsnav::io::AllanChannelResult a;
  a.name = "acc_x_mps2";
  a.unit = {"m/s^2", "accel", 1.0};
  a.fit.n.valid = true;     // line reading only
  a.fit.n.value = 1e-3;
  a.fit.n.tau_s = 1.0;
  run.channels = {g, a};
  memsnav::test::ScratchDir d("imu_yaml");
  memsnav::io::write_imu_yaml(d.path() / "imu.yaml", run);
  const std::string y = slurp(d.path() / "imu.yaml");

  const std::string gn = line_of(y, "gyroscope_noise_density");
  EXPECT_NE(gn.find("2.000000e-04"), std::string::npos) << y;
  EXPECT_NE(gn.find("gyro_z_radps, sum fit, 1 sigma 1.00e-06"), std::string::npos) << gn;
  EXPECT_EQ(gn.find("FLAG"), std::string::npos) << gn;

  const std::string gk = line_of(y, "gyroscope_random_walk");
  EXPECT_NE(gk.find("3.000000e-06"), std::string::npos) << gk;
  EXPECT_NE(gk.find("FLAG: weakly supported"), std::string::npos) << gk;

  const std::string an = line_of(y, "accelerometer_noise_density");
  EXPECT_NE(an.find("1.000000e-03"), std::string::npos) << an;
  EXPECT_NE(an.find("acc_x_mps2, -1/2 line at tau = 1 s"), std::string::npos) << an;

  const std::string ak = line_of(y, "accelerometer_random_walk");
  EXPECT_NE(ak.find("0.000000e+00"), std::string::npos) << ak;
  EXPECT_NE(ak.find("not visible in the data"), std::string::npos) << ak;
}

}  // namespace
