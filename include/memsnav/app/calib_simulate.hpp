#pragma once
// Job `calib simulate`: synthetic recordings with known truth to try the calibrations on
// (multi-position imu_tk pair + truth .calib files, rate table, temperature sweep, the src/sim test bed
// swept in temperature with its TEMP pin, continuous tumble).
#include <cstdint>
#include <string>
#include <vector>

namespace memsnav::app {

struct SimulateRequest {
  std::string what;   ///< multi-position | rate-table | thermal | testbed-thermal | tumble
  std::string out;    ///< prefix for multi-position, file otherwise
  std::uint64_t seed = 1;
  std::size_t poses = 30;                    ///< multi-position: static poses after the initial interval
  int axes = 3;                              ///< tumble: measured axes 1-3
  std::string sequence = "+x,-x,+y,-y,+z,-z";  ///< tumble: poses in order
  double tilt_deg = 0.0;                     ///< tumble: random tilt of each pose, deg
  double ramp_K_per_s = 0.02, duration_s = 2000.0, ambient_degC = 0.0;  ///< testbed-thermal: K/s, s, degC
};

struct SimulateResult {
  std::vector<std::string> files;  ///< written
  std::string summary;             ///< one line: what was written, with the truth
};

/// RequestError("what") for an unknown kind.
SimulateResult calib_simulate(const SimulateRequest& request);

}  // namespace memsnav::app
