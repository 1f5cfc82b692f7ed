#pragma once
// Scripted simulator paths as YAML (scenarios/*.yaml, format in docs/simulator.md):
//
//   format_version: 1
//   type: scenario
//   name: square
//   preroll_s: 20            # still time before the first segment, s (default 20)
//   postroll_s: 10           # still time after the last one, s (default 10)
//   initial_heading_deg: 0   # deg, clockwise from n-x (default 0)
//   vibration: {along_mps2: 0.05, across_mps2: 0.03, frequency_hz: 3}   # default: none
//   segments:
//     - move: {dx_m: 0, dy_m: -0.91, duration_s: 9, ramp_s: 1.5}        # ramp_s default 1.0
//     - wait: {duration_s: 5}
//     - turn: {angle_deg: 90, rate_dps: 20, ramp_s: 0.5}                 # ramp_s default 0.5
//
// Every defect (unknown key, missing key, wrong type, NaN, negative duration, ramp longer than half a
// move, zero turn rate, empty segment list) is an InputError naming the file, line and key.
#include <string>
#include <vector>

#include "memsnav/sim/trajectory.hpp"

namespace memsnav::io {

struct ScenarioSpec {
  std::string name = "script";
  sim::PlanarParams common{.preroll_s = 20.0, .postroll_s = 10.0, .initial_heading_rad = 0.0,
                           .vibration = sim::Vibration::none()};
  std::vector<sim::Segment> segments;
  /// The trajectory (sim::make_script). The spec is validated at load, so this does not throw.
  std::unique_ptr<sim::Trajectory> make() const;
};

/// Load a scenario file. Throws InputError (file, line, key).
ScenarioSpec load_scenario(const std::string& path);
/// Parse scenario YAML text; `source_name` names it in errors.
ScenarioSpec parse_scenario(const std::string& yaml_text, const std::string& source_name);

}  // namespace memsnav::io
