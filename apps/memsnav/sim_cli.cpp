// The CLI side of the simulator helpers (sim_cli.hpp): the library's versions, with errors placed on
// the command line.
#include "sim_cli.hpp"

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::cli::simcli {

namespace {
const std::string kWhere = "<command line>";
}

std::shared_ptr<const sim::Trajectory> make_scenario(const std::string& name_or_yaml, double preroll_s,
                                                     double duration_s) {
  return io::sim_scenario(name_or_yaml, preroll_s, duration_s, kWhere);
}

sim::ErrorSwitches preset(const std::string& name) { return io::sim_error_preset(name, kWhere); }

void apply_switches(sim::ErrorSwitches& sw, const std::string& comma_list, bool on) {
  io::apply_sim_error_switches(sw, comma_list, on, kWhere);
}

sensor::TestBedConfig load_config(const std::string& testbed, const std::vector<std::string>& profiles) {
  sensor::TestBedConfig cfg = io::load_testbed(testbed);
  for (const std::string& p : profiles) {
    const std::string type = io::profile_type(p);
    if (type == "testbed") {
      cfg = io::load_testbed(p);
    } else if (type == "accelerometer") {
      cfg.accelerometer = io::load_profile(p);
    } else if (type == "gyroscope") {
      cfg.gyroscope = io::load_profile(p);
    } else {
      throw InputError(p, 0, "type", "not a sensor or test-bed profile");
    }
  }
  return cfg;
}

}  // namespace memsnav::cli::simcli
