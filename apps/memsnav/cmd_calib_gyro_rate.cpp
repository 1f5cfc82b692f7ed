// `memsnav calib gyro-rate --still F --rotating F --rate-dps R`: the report's 6.7.5 two-recording gyro
// sensitivity (app::calib_gyro_rate). Plateaus of one recording: `calib rate-table`.
#include <fmt/format.h>

#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_gyro_rate.hpp"

namespace memsnav::cli::calib {
namespace calib_gyro_rate_command {
namespace {

const CalibSubcommand sub{60, [](CLI::App& calib) {
  struct A {
    app::GyroRateRequest q;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("gyro-rate",
                                 "Report 6.7.5: gyro sensitivity S = (V_rot - V_still)/rate from a still and a rate-table recording");
  c->add_option("--still", q.still, "Recording at rest")->required();
  c->add_option("--rotating", q.rotating, "Recording on the rate table at the known rate")->required();
  c->add_option("--rate-dps", q.rate_dps, "Table rate, deg/s (clockwise positive; the report's Table 13 used -2)")->required();
  c->add_option("--channel", q.channel, "Gyro channel (default gyro_z_counts)");
  c->add_option("--points", q.points, "Average only the first N samples of each file (default all)")->check(CLI::PositiveNumber);
  c->add_option("--testbed", q.testbed, "Test bed giving the ADC (bits, vref) and sensors (default testbed-2007)");
  c->add_option("--store", q.store, "Save the result in this calibration store folder (<DIR>/<serial>/<stamp>_<method>.yaml)");
  c->add_option("--serial", q.serial, "Sensor/unit serial for --store ([A-Za-z0-9._-])");
  c->add_flag("--json", a->as_json, "Print one JSON object instead of text");
  c->callback([a] {
    const auto r = run_request([&] { return app::calib_gyro_rate(a->q); });
    const std::string text = fmt::format(
        "still {:.6f} V, rotating at {:.6g} deg/s {:.6f} V, difference {:.6f} V\n"
        "sensitivity = {:.4f} mV/deg/s (datasheet {:.4g}..{:.4g}: {})\n",
        r.v_still_V, r.rate_dps, r.v_rotating_V, r.v_rotating_V - r.v_still_V, r.sensitivity_mV_per_dps, r.datasheet_min_mV_per_dps,
        r.datasheet_max_mV_per_dps, r.within_datasheet ? "within" : "OUTSIDE");
    print_json_or(a->as_json,
                  nlohmann::json{{"channel", r.channel}, {"v_still_V", r.v_still_V}, {"v_rotating_V", r.v_rotating_V},
                                 {"rate_dps", r.rate_dps}, {"sensitivity_mV_per_dps", r.sensitivity_mV_per_dps},
                                 {"sensitivity_V_per_radps", r.sensitivity_V_per_radps}, {"within_datasheet", r.within_datasheet}},
                  text, r.calibration_id);
  });
}};

}  // namespace
}  // namespace calib_gyro_rate_command
}  // namespace memsnav::cli::calib
