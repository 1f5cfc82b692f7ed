// `memsnav calib rnull --null0-V V`: the report's 6.7.4 null-adjust resistor (app::calib_rnull).
#include <fmt/format.h>

#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_design.hpp"

namespace memsnav::cli::calib {
namespace calib_rnull_command {
namespace {

const CalibSubcommand sub{90, [](CLI::App& calib) {
  struct A {
    app::RnullRequest q;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("rnull", "Report 6.7.4 null-adjust resistor R_NULL = V_ref * R_OUT / (V_NULL0 - V_NULL1)");
  c->add_option("--null0-V", q.null0_V, "Measured null without adjustment, V (the report's unit: 2.57)")->required();
  c->add_option("--null1-V", q.null1_V, "Wanted null, V (default 2.5)");
  c->add_option("--rout-kohm", q.rout_kohm, "R_OUT, kohm (default 180, ADXRS150)")->check(CLI::PositiveNumber);
  c->add_option("--vref-V", q.vref_V, "Reference in the formula, V (default 2.5)")->check(CLI::PositiveNumber);
  c->add_option("--store", q.store, "Save the result in this calibration store folder (<DIR>/<serial>/<stamp>_<method>.yaml)");
  c->add_option("--serial", q.serial, "Sensor/unit serial for --store ([A-Za-z0-9._-])");
  c->add_flag("--json", a->as_json, "Print JSON");
  c->callback([a] {
    const auto r = run_request({{"null0_V", "--null0-V"}, {"null1_V", "--null1-V"}}, [&] { return app::calib_rnull(a->q); });
    const auto& rq = a->q;
    const auto& R = r.resistor;
    print_json_or(a->as_json,
                  nlohmann::json{{"null0_V", rq.null0_V}, {"null1_V", rq.null1_V}, {"R_null_ohm", R.R_ohm},
                                 {"connect_to", R.to_supply ? "supply" : "ground"}},
                  fmt::format("R_NULL = {:.4g} Mohm from SUMJ (pin 3) to {} (null {:.4g} V -> {:.4g} V)\n", R.R_ohm * 1e-6,
                              R.to_supply ? "the supply (null decreases)" : "ground (null increases)", rq.null0_V, rq.null1_V),
                  r.calibration_id);
  });
}};

}  // namespace
}  // namespace calib_rnull_command
}  // namespace memsnav::cli::calib
