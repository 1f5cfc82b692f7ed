// `memsnav calib multi-position`: imu_tk-method accelerometer (9 parameters) and gyro (12) calibration
// from static poses (app::calib_multi_position).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_multi_position.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::cli::calib {
namespace calib_multi_position_command {
namespace {

void print_model(const char* name, const memsnav::calib::TriadModel& m, const char* kunit) {
  std::cout << fmt::format("{} T (misalignment, dimensionless):\n", name);
  for (int r = 0; r < 3; ++r) std::cout << fmt::format("  {:12.7f} {:12.7f} {:12.7f}\n", m.T(r, 0), m.T(r, 1), m.T(r, 2));
  std::cout << fmt::format("{} K ({}): {:.7g} {:.7g} {:.7g}\n", name, kunit, m.K(0), m.K(1), m.K(2));
  std::cout << fmt::format("{} b (raw units): {:.2f} {:.2f} {:.2f}\n", name, m.b(0), m.b(1), m.b(2));
}

void print_text(const app::MultiPositionJobResult& out) {
  const auto& r = out.fit;
  const auto& j = out.report;
  const auto& acc = r.acc;
  using units::rad_to_deg;
  std::cout << fmt::format("static poses detected: {} (threshold {:.4g} x initial-interval variance measure {:.4g} raw^2)\n",
                           acc.poses.size(), out.threshold_multiplier, r.detection.init_measure);
  std::cout << fmt::format("coverage: eigenvalues of mean u u^T {:.3f} {:.3f} {:.3f} (ratio {:.3f}); axis up/down poses x {}/{} y {}/{} z {}/{}\n",
                           acc.coverage.eigenvalues(0), acc.coverage.eigenvalues(1), acc.coverage.eigenvalues(2),
                           acc.coverage.ratio, acc.coverage.positive_per_axis(0), acc.coverage.negative_per_axis(0),
                           acc.coverage.positive_per_axis(1), acc.coverage.negative_per_axis(1),
                           acc.coverage.positive_per_axis(2), acc.coverage.negative_per_axis(2));
  std::cout << fmt::format("| |a| - g | before: mean {:.4f} RMS {:.4f} max {:.4f} m/s^2\n", acc.before.mean_abs, acc.before.rms, acc.before.max_abs);
  std::cout << fmt::format("| |a| - g | after:  mean {:.5f} RMS {:.5f} max {:.5f} m/s^2 ({:.3f} mg RMS)\n", acc.after.mean_abs,
                           acc.after.rms, acc.after.max_abs, units::mps2_to_mg(acc.after.rms));
  std::cout << fmt::format("accelerometer fit: {} iterations, condition number {:.3g}, sigma {:.3g} m/s^2\n", acc.iterations,
                           acc.diagnostics.condition_number, acc.diagnostics.sigma);
  print_model("acc", acc.model, "m/s^2 per raw unit");
  std::cout << fmt::format("acc bias std (raw units): {:.3f} {:.3f} {:.3f}\n", acc.diagnostics.param_std(6),
                           acc.diagnostics.param_std(7), acc.diagnostics.param_std(8));
  if (r.has_gyro) {
    std::cout << fmt::format("gyro: {} rotations; gravity-direction residual RMS before {:.3f} deg, after {:.4f} deg; condition number {:.3g}\n",
                             r.gyro.residual_after_rad.size(), rad_to_deg(r.gyro.rms_before_rad),
                             rad_to_deg(r.gyro.rms_after_rad), r.gyro.diagnostics.condition_number);
    print_model("gyro", r.gyro.model, "rad/s per raw unit");
  }
  if (j["accelerometer"].contains("cross_check")) {
    const auto& c = j["accelerometer"]["cross_check"];
    std::cout << fmt::format("cross-check acc vs {}: max |dT| {:.2e}, max |dK/K| {:.2e}, max |db| {:.2f} raw; its | |a| - g | RMS on our poses {:.5f} m/s^2\n",
                             c["file"].get<std::string>(), c["max_abs_T_difference"].get<double>(),
                             c["max_rel_K_difference"].get<double>(), c["max_abs_b_difference_counts"].get<double>(),
                             c["gravity_norm_residual_on_our_poses"]["rms_mps2"].get<double>());
  }
  if (r.has_gyro && j["gyroscope"].contains("cross_check")) {
    const auto& c = j["gyroscope"]["cross_check"];
    std::cout << fmt::format("cross-check gyro vs {}: max |dT| {:.2e}, max |dK/K| {:.2e}, max |db| {:.2f} raw\n",
                             c["file"].get<std::string>(), c["max_abs_T_difference"].get<double>(),
                             c["max_rel_K_difference"].get<double>(), c["max_abs_b_difference_counts"].get<double>());
  }
  if (!out.calibration_id.empty()) std::cout << "calibration id: " << out.calibration_id << "\n";
  for (const auto& f : out.figures) std::cout << "figure: " << f << "\n";
}

const CalibSubcommand sub{30, [](CLI::App& calib) {
  struct A {
    app::MultiPositionRequest q;
    std::string acc_cols, gyro_cols;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("multi-position",
                                 "Accelerometer (9 params) + gyro (12 params) calibration from static poses, imu_tk method");
  c->add_option("file", q.input.file, "Recording: imu_tk accelerometer .mat text, MPU6050 CSV, or CSV")->required();
  c->add_option("--gyro-file", q.input.gyro_file, "imu_tk gyro .mat text (same timestamps)");
  c->add_option("--format", q.input.format, "imu_tk | mpu6050 | csv | auto (default auto: .mat -> imu_tk, acc_x_g column -> mpu6050)");
  c->add_option("--t-col", q.input.t_col, "CSV time column, s (default t_s)");
  c->add_option("--acc-cols", a->acc_cols, "CSV accelerometer columns x,y,z (raw counts or any unit)");
  c->add_option("--gyro-cols", a->gyro_cols, "CSV gyro columns x,y,z (raw counts or any unit)");
  c->add_option("--g", q.g, "Local gravity magnitude, m/s^2 (default 9.81744)");
  c->add_option("--init-interval-s", q.init_interval_s, "Still interval at the start, s (default 50)");
  c->add_option("--threshold-multiplier", q.threshold_multiplier, "Static threshold = this x initial-interval variance (default 6)");
  c->add_option("--window-s", q.window_s, "Variance window, s (default 1)");
  c->add_option("--min-static-s", q.min_static_s, "Shortest static pose kept, s (default 1)");
  c->add_option("--trim-s", q.trim_s, "Trim from both ends of each static pose, s (default 0)");
  c->add_option("--more", q.more, "More recordings (same format) whose static poses are pooled for the accelerometer fit (disables the gyro fit)");
  c->add_option("--min-poses", q.min_poses, "Fewer static poses is an error (default 12, never below 9)");
  c->add_option("--acc-init-bias", q.acc_init_bias, "Initial accelerometer bias, raw units (1 or 3 values; default imu_tk 32768, else mid-range of the poses)")->delimiter(',');
  c->add_option("--acc-init-scale", q.acc_init_scale, "Initial accelerometer scale, m/s^2 per raw unit (default g / mean |raw - b0|)")->delimiter(',');
  c->add_option("--gyro-init-scale", q.gyro_init_scale, "Initial gyro scale, rad/s per raw unit (default imu_tk 1/6258, mpu6050 -pi/180,pi/180,pi/180, else 1)")->delimiter(',');
  c->add_flag("--no-gyro", q.no_gyro, "Fit the accelerometer only");
  c->add_flag("--uniform-dt", q.uniform_dt, "Integrate with sample index x mean dt (default for mpu6050)");
  c->add_flag("--actual-dt", q.actual_dt, "Integrate with the recorded timestamps even for mpu6050");
  c->add_flag("--json", a->as_json, "Print the full result as JSON");
  c->add_option("--plot", q.plot_dir, "Write figures (PNG) into this folder");
  c->add_option("--store", q.store, "Calibration store root (versioned <serial>/<timestamp>_multi-position.yaml)");
  c->add_option("--serial", q.serial, "Sensor serial for --store");
  c->add_option("--profile", q.profile, "Profile name recorded with the calibration");
  c->add_option("--write-calib", q.write_calib, "Also write imu_tk-format PREFIX_acc.calib / PREFIX_gyro.calib");
  c->add_option("--compare-acc-calib", q.compare_acc_calib, "imu_tk .calib to cross-check the accelerometer result against");
  c->add_option("--compare-gyro-calib", q.compare_gyro_calib, "imu_tk .calib to cross-check the gyro result against");
  c->callback([a] {
    a->q.input.acc_cols = split_list(a->acc_cols);
    a->q.input.gyro_cols = split_list(a->gyro_cols);
    a->q.progress = stderr_progress();
    const auto out = run_request({{"file", "FILE"}}, [&] { return app::calib_multi_position(a->q); });
    if (a->as_json) std::cout << out.report.dump(2) << "\n";
    else print_text(out);
  });
}};

}  // namespace
}  // namespace calib_multi_position_command
}  // namespace memsnav::cli::calib
