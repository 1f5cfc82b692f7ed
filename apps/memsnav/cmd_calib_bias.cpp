// `memsnav calib bias FILE`: biases from a still recording (app::calib_bias). A test-bed recording
// gives the report's step 1 per channel (gyro first, then the accelerometers); an IMU recording gives
// the gyro bias triad with nominal scales, storable for `calib apply`.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "command.hpp"
#include "memsnav/app/calib_bias.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::cli::calib {
namespace calib_bias_command {
namespace {

using nlohmann::json;

void print_testbed(const app::BiasResult& r, bool as_json) {
  json j = json::array();
  std::string text;
  for (const auto& c : r.channels) {
    const auto& b = c.bias;
    j.push_back({{"channel", b.channel}, {"mean", b.mean}, {"mean_V", b.mean_V}, {"std", b.stddev}, {"std_V", c.std_V},
                 {"first", b.used.begin}, {"count", b.used.size()}, {"saturated", b.saturated}});
    text += fmt::format("{:<16} frames {:>5}..{:<5} mean {:.4f} {} = {:.6f} V  (std {:.3f} mV){}\n", b.channel, b.used.begin,
                        b.used.end - 1, b.mean, c.unit, b.mean_V, c.std_V * 1e3,
                        b.saturated ? fmt::format(", {} saturated", b.saturated) : "");
  }
  print_json_or(as_json, json{{"method", "bias-average"}, {"points", r.points}, {"channels", j}}, text, r.calibration_id);
}

void print_imu(const app::BiasResult& r, bool as_json) {
  using units::rad_to_deg;
  const auto& gm = r.gyro;
  const auto& sd = r.gyro_std;
  if (as_json) {
    json j{{"method", "still-bias"}, {"format", r.format}, {"samples", r.samples}, {"points", r.points}, {"duration_s", r.duration_s},
           {"gyro_bias_raw", {gm.b(0), gm.b(1), gm.b(2)}}, {"gyro_scale_radps_per_raw", {gm.K(0), gm.K(1), gm.K(2)}},
           {"gyro_std_raw", {sd(0), sd(1), sd(2)}}, {"acc_mean_raw", {r.acc_mean(0), r.acc_mean(1), r.acc_mean(2)}},
           {"acc_mean_norm_mps2", r.acc.apply(r.acc_mean).norm()}};
    if (!r.calibration_id.empty()) j["calibration_id"] = r.calibration_id;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{} samples, {:.1f} s\n", r.samples, r.duration_s);
  std::cout << fmt::format("gyro bias (raw units): {:.4f} {:.4f} {:.4f}  = {:.4f} {:.4f} {:.4f} deg/s after scale; sample std {:.3f} {:.3f} {:.3f} raw\n",
                           gm.b(0), gm.b(1), gm.b(2), rad_to_deg(gm.K(0) * gm.b(0)), rad_to_deg(gm.K(1) * gm.b(1)),
                           rad_to_deg(gm.K(2) * gm.b(2)), sd(0), sd(1), sd(2));
  std::cout << fmt::format("accelerometer mean (raw): {:.5f} {:.5f} {:.5f}, |mean| {:.5f} raw = {:.4f} m/s^2 with the nominal scale\n",
                           r.acc_mean(0), r.acc_mean(1), r.acc_mean(2), r.acc_mean.norm(), r.acc.apply(r.acc_mean).norm());
  if (!r.calibration_id.empty()) std::cout << "calibration id: " << r.calibration_id << "\n";
}

const CalibSubcommand sub{10, [](CLI::App& calib) {
  struct A {
    app::BiasRequest q;
    std::string acc_cols, gyro_cols;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto* c = calib.add_subcommand("bias",
                                 "Biases from a still recording. Test-bed recording: the report's 5.2.1/5.3 step 1, gyro over frames "
                                 "0..N-1 then the accelerometers over N..2N-1 (counts and V). IMU recording (imu_tk, mpu6050, csv): "
                                 "gyro bias triad with nominal scales, stored for `calib apply`");
  auto& q = a->q;
  c->add_option("FILE", q.file, "Still recording: test-bed CSV t_s,acc_x_counts,... (or one number per line), imu_tk .mat, MPU6050 CSV, CSV")
      ->required();
  c->add_option("--format", q.format, "auto | testbed | imu_tk | mpu6050 | csv (default auto: --acc-cols -> csv, .mat -> imu_tk, "
                                      "acc_x_g column -> mpu6050, else testbed)");
  c->add_option("--points", q.points, "Samples averaged per channel (default: test bed's calibration_points, 50; IMU: all)")
      ->check(CLI::PositiveNumber);
  c->add_flag("--same-window", q.same_window, "Test bed: average all channels over the same first N frames");
  c->add_option("--channel", q.legacy_channel, "Test bed: channel name for a one-number-per-line file (default gyro_z_counts)");
  c->add_option("--testbed", q.testbed, "Test bed giving the ADC (bits, vref) and sensors (default testbed-2007)");
  c->add_option("--gyro-file", q.gyro_file, "imu_tk: gyro .mat text beside the accelerometer FILE (same timestamps)");
  c->add_option("--t-col", q.t_col, "CSV time column, s (default t_s)");
  c->add_option("--acc-cols", a->acc_cols, "CSV accelerometer columns x,y,z");
  c->add_option("--gyro-cols", a->gyro_cols, "CSV gyro columns x,y,z");
  c->add_option("--acc-scale", q.acc_scale, "IMU: nominal accelerometer scale, m/s^2 per raw unit (default mpu6050 9.80665, else 1)")
      ->delimiter(',');
  c->add_option("--gyro-scale", q.gyro_scale, "IMU: nominal gyro scale, rad/s per raw unit (default mpu6050 -pi/180,pi/180,pi/180, else 1)")
      ->delimiter(',');
  c->add_option("--store", q.store, "Save the result in this calibration store folder (<DIR>/<serial>/<stamp>_<method>.yaml)");
  c->add_option("--serial", q.serial, "Sensor/unit serial for --store ([A-Za-z0-9._-])");
  c->add_option("--profile", q.profile, "IMU: profile name recorded with the calibration");
  c->add_flag("--json", a->as_json, "Print one JSON object instead of text");
  c->callback([a] {
    a->q.acc_cols = split_list(a->acc_cols);
    a->q.gyro_cols = split_list(a->gyro_cols);
    const auto r = run_request({{"legacy_channel", "--channel"}}, [&] { return app::calib_bias(a->q); });
    if (r.imu()) print_imu(r, a->as_json);
    else print_testbed(r, a->as_json);
  });
}};

// The former `calib still-bias` is `calib bias` on an IMU recording: the old name says so and exits 64.
const CalibSubcommand old_name{11, [](CLI::App& calib) {
  auto* c = calib.add_subcommand("still-bias", "");
  c->group("");
  c->set_help_flag();
  c->prefix_command();
  c->allow_extras();
  c->callback([] {
    std::cerr << "memsnav: error: memsnav calib still-bias was merged into memsnav calib bias: use `memsnav calib bias FILE`\n";
    set_exit_code(kExitUsage);
  });
}};

}  // namespace
}  // namespace calib_bias_command
}  // namespace memsnav::cli::calib
