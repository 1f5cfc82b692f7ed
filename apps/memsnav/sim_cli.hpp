#pragma once
// The simulator helpers of `memsnav simulate` (cmd_simulate.cpp): scenario lookup, error presets and
// switches, test-bed loading. They call the library's versions (io/formats/sim.hpp, which the "sim:"
// source scheme uses) with errors placed on "<command line>" (sim_cli.cpp).
#include <memory>
#include <string>
#include <vector>

#include "memsnav/sensor/profile.hpp"
#include "memsnav/sim/error_model.hpp"
#include "memsnav/sim/trajectory.hpp"

namespace memsnav::cli::simcli {

/// A built-in scenario name (sim::scenario_names()) or a scripted path file (*.yaml / *.yml or any
/// argument containing '/'). preroll_s < 0 keeps the default; duration_s sets the "stationary" length.
/// Unknown names and bad files throw InputError.
std::shared_ptr<const sim::Trajectory> make_scenario(const std::string& name_or_yaml, double preroll_s,
                                                     double duration_s);

/// "all" | "none" | "report" (report_2007). InputError otherwise.
sim::ErrorSwitches preset(const std::string& name);

/// Apply a comma-separated list of switch names (on = enable). InputError naming the bad switch.
void apply_switches(sim::ErrorSwitches& sw, const std::string& comma_list, bool on);

/// Load the test bed `testbed` and replace its sensors by any sensor profiles in `profiles`
/// (accelerometer or gyroscope profiles; a test-bed profile there replaces the whole test bed).
sensor::TestBedConfig load_config(const std::string& testbed, const std::vector<std::string>& profiles);

}  // namespace memsnav::cli::simcli
