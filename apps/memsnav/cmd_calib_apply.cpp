// `memsnav calib apply FILE --calibration ID`: a stored triad calibration applied to a recording
// (app::calib_apply), output CSV in m/s^2 and rad/s, optional turn check.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_apply.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::cli::calib {
namespace calib_apply_command {
namespace {

const CalibSubcommand sub{40, [](CLI::App& calib) {
  struct A {
    app::ApplyRequest q;
    std::string acc_cols, gyro_cols;
    bool integrate = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("apply", "Apply a stored calibration (multi-position or bias) to a recording (output CSV in m/s^2, rad/s)");
  c->add_option("file", q.input.file, "Recording: imu_tk accelerometer .mat text, MPU6050 CSV, or CSV")->required();
  c->add_option("--gyro-file", q.input.gyro_file, "imu_tk gyro .mat text (same timestamps)");
  c->add_option("--format", q.input.format, "imu_tk | mpu6050 | csv | auto (default auto: .mat -> imu_tk, acc_x_g column -> mpu6050)");
  c->add_option("--t-col", q.input.t_col, "CSV time column, s (default t_s)");
  c->add_option("--acc-cols", a->acc_cols, "CSV accelerometer columns x,y,z (raw counts or any unit)");
  c->add_option("--gyro-cols", a->gyro_cols, "CSV gyro columns x,y,z (raw counts or any unit)");
  c->add_option("--calibration", q.calibration, "Calibration id (with --store) or path to a calibration YAML")->required();
  c->add_option("--store", q.store, "Calibration store root");
  c->add_option("--out", q.out, "Output CSV (its '# calibration_id:' line records what was applied)");
  c->add_flag("--uniform-dt", q.uniform_dt, "Use sample index x mean dt (default for mpu6050)");
  c->add_flag("--integrate", a->integrate, "Print the integrated rotation of the calibrated gyro, deg");
  c->add_option("--gyro-bias-from-first-s", q.gyro_bias_from_first_s, "Re-estimate the gyro bias from the first N s of this recording, s");
  c->callback([a] {
    a->q.input.acc_cols = split_list(a->acc_cols);
    a->q.input.gyro_cols = split_list(a->gyro_cols);
    const auto r = run_request([&] { return app::calib_apply(a->q); });
    if (!a->q.out.empty())
      std::cout << "wrote " << r.samples << " calibrated samples to " << a->q.out << " (calibration " << r.calibration_id << ")\n";
    if (a->integrate && r.has_gyro) {
      using units::rad_to_deg;
      std::cout << fmt::format("integrated gyro, per body axis (sum w dt): x {:.1f} y {:.1f} z {:.1f} deg; net rotation {:.1f} deg\n",
                               rad_to_deg(r.integrated_rad(0)), rad_to_deg(r.integrated_rad(1)), rad_to_deg(r.integrated_rad(2)),
                               rad_to_deg(r.net_rotation_rad));
    }
  });
}};

}  // namespace
}  // namespace calib_apply_command
}  // namespace memsnav::cli::calib
