// `memsnav calib simulate KIND --out PATH`: synthetic recordings with known truth (app::calib_simulate).
#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_simulate.hpp"

namespace memsnav::cli::calib {
namespace calib_simulate_command {
namespace {

const CalibSubcommand sub{80, [](CLI::App& calib) {
  auto q = std::make_shared<app::SimulateRequest>();
  auto* c = calib.add_subcommand("simulate", "Write a synthetic recording with known truth to try the calibrations on");
  c->add_option("what", q->what, "multi-position | rate-table | thermal | testbed-thermal (src/sim test bed, TEMP pin) | tumble")->required();
  c->add_option("--axes", q->axes, "tumble: measured axes 1-3 (default 3)");
  c->add_option("--sequence", q->sequence, "tumble: poses in order, comma list of +x -x +y -y +z -z 0 (default +x,-x,+y,-y,+z,-z)");
  c->add_option("--tilt-deg", q->tilt_deg, "tumble: random tilt of each pose off its axis, deg (default 0)");
  c->add_option("--ramp-K-per-s", q->ramp_K_per_s, "testbed-thermal: ambient ramp, K/s (default 0.02)");
  c->add_option("--duration-s", q->duration_s, "testbed-thermal: length, s (default 2000)");
  c->add_option("--ambient-degC", q->ambient_degC, "testbed-thermal: ambient at the start, degC (default 0)");
  c->add_option("--out", q->out, "Output (prefix for multi-position, file otherwise)")->required();
  c->add_option("--seed", q->seed, "Random seed (default 1)");
  c->add_option("--poses", q->poses, "Static poses after the initial interval (multi-position, default 30)");
  c->callback([q] {
    const auto r = run_request({{"what", "KIND"}}, [&] { return app::calib_simulate(*q); });
    std::cout << r.summary << "\n";
  });
}};

}  // namespace
}  // namespace calib_simulate_command
}  // namespace memsnav::cli::calib
