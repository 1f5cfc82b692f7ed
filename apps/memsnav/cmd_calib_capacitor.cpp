// `memsnav calib capacitor --profile P --bandwidth-hz F`: the report's 6.2 output capacitor
// (app::calib_capacitor).
#include <fmt/format.h>

#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_design.hpp"

namespace memsnav::cli::calib {
namespace calib_capacitor_command {
namespace {

const CalibSubcommand sub{91, [](CLI::App& calib) {
  struct A {
    app::CapacitorRequest q;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto* c = calib.add_subcommand("capacitor", "Report 6.2: output capacitor for a wanted bandwidth, C = 1/(2 pi R f)");
  c->add_option("--profile", a->q.profile, "Sensor profile (adxl203, adxrs150, ... or a .yaml path)")->required();
  c->add_option("--bandwidth-hz", a->q.bandwidth_hz, "Wanted -3 dB bandwidth, Hz")->required()->check(CLI::PositiveNumber);
  c->add_flag("--json", a->as_json, "Print JSON");
  c->callback([a] {
    const auto r = run_request([&] { return app::calib_capacitor(a->q); });
    const double f = a->q.bandwidth_hz;
    print_json_or(a->as_json,
                  nlohmann::json{{"profile", r.profile}, {"bandwidth_hz", f}, {"R_ohm", r.R_ohm}, {"C_F", r.C_F},
                                 {"C_F_for_R_max", r.C_F_for_R_max}, {"C_F_for_R_min", r.C_F_for_R_min},
                                 {"within_allowed_range", r.within_allowed_range}},
                  fmt::format("{}: C = {:.4g} uF for {:.4g} Hz with R = {:.4g} kohm (R tolerance -> {:.4g}..{:.4g} uF){}\n",
                              r.profile, r.C_F * 1e6, f, r.R_ohm * 1e-3, r.C_F_for_R_max * 1e6, r.C_F_for_R_min * 1e6,
                              r.within_allowed_range ? "" : "  WARNING: outside the data sheet's capacitor range"),
                  "");
  });
}};

}  // namespace
}  // namespace calib_capacitor_command
}  // namespace memsnav::cli::calib
