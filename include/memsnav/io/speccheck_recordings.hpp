#pragma once
// spec-check from test-bed recordings (CSV with t_s and acc_x_counts, acc_y_counts, gyro_z_counts,
// optional gyro_temp_counts; _V columns are accepted too): means with 95 % confidence, noise densities
// by Welch PSD with the test bed's RC filter divided out, tempcos by line fits against the gyro's TEMP
// channel. Produces speccheck::SpecMeasurements for speccheck::evaluate().
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/sensor/profile.hpp"
#include "memsnav/speccheck/speccheck.hpp"

namespace memsnav::io {

struct RecordingInputs {
  std::string zero_g;                   ///< still, level: zero-g bias (and null/noise without `still`)
  std::vector<std::string> plus_g;      ///< "[x=|y=]FILE", axis held at +1 g
  std::vector<std::string> minus_g;     ///< "[x=|y=]FILE", axis held at -1 g
  std::string still;                    ///< still recording for the gyro null and the noise densities
  std::vector<std::string> rate_table;  ///< "DPS=FILE": constant rate DPS (deg/s, clockwise positive)
  std::vector<std::string> self_test;   ///< "PIN=LOWFILE,HIGHFILE"
  std::string temp_sweep;               ///< still over a temperature change, with gyro_temp_counts
  std::optional<std::pair<double, double>> noise_band;  ///< Hz; default 0.01..0.1 x sample rate
  std::optional<double> supply_V;       ///< V; default the test bed's supply
};

/// "F1,F2" in Hz, 0 <= F1 < F2. InputError naming `option` otherwise.
std::pair<double, double> parse_band(const std::string& text, const std::string& option);

/// Measure everything the inputs allow. progress receives one line per file read. InputError for
/// unreadable files, missing channels, a +1 g without its -1 g (or without --zero-g), bad "KEY=FILE" syntax.
speccheck::SpecMeasurements measure_from_recordings(const sensor::TestBedConfig& tb, const RecordingInputs& in,
                                                    const std::function<void(const std::string&)>& progress);

}  // namespace memsnav::io
