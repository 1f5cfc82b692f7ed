#pragma once
// Processing methods of the experiments (see Method in monte_carlo.hpp), on one in-memory recording of
// raw counts. Every method goes through the conversion stage (nav::ImuConverter) and a navigator
// (nav::make_navigator), so a navigator added to the factory is an experiment method at once.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "memsnav/experiment/monte_carlo.hpp"
#include "memsnav/legacy/pipeline.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::experiment {

/// One recording: every frame after Start (calibration frames first), raw counts.
struct Recording {
  std::vector<std::int64_t> t_ns;
  std::vector<double> acc_x_counts, acc_y_counts, gyro_counts;
  /// Per frame: the unit is at rest (the trajectory's truth), what an operator pressing the report's
  /// button at each stop would signal; empty when unknown. Sent as still_start/still_end events only
  /// when process() is asked to (still_events).
  std::vector<std::uint8_t> still;
  std::size_t size() const { return t_ns.size(); }
};

/// Navigator configuration for the digital twin: the front end of `tb` and the process noise of the
/// simulator's error model (model_noise: white noise through the RC filter, noise spikes and dithered
/// quantisation as white densities; the Gauss-Markov bias instability and the bias random walk as bias
/// random walks, q = 2 sigma^2 / tau + walk^2), the still-period update sigmas and a zero-velocity
/// detector (kind shoe on the planar axes, sigmas of one ADC count) fitted to the 10-bit, 6 Hz unit.
nav::NavConfig twin_nav_config(const sensor::TestBedConfig& tb, const sim::ErrorSwitches& sw,
                               const sim::ErrorParams& p);

/// Extra inputs of a navigator method: its configuration (nullptr: defaults from the front end) and
/// whether the recording's still flags are signalled as still_start/still_end events.
struct NavigatorAids {
  const nav::NavConfig* config = nullptr;
  bool still_events = false;
};

/// Estimated track at every data sample (index 0 = first data sample, position 0), n frame.
struct Track {
  std::vector<double> x_m, y_m, heading_deg;
  double bias_acc_x_V = 0.0, bias_acc_y_V = 0.0, bias_gyro_V = 0.0;  ///< first bias used, V
};

/// Process `rec`: frames [0, M) calibrate the gyro, [M, 2M) the accelerometers (report 5.3), frames
/// [2M, end) are integrated. `threshold_mps2` applies to the legacy methods only (forced on/off by
/// legacy_threshold / legacy_nothreshold, 0.15 m/s^2 when forced on). Throws std::invalid_argument
/// when the recording is shorter than 2M + 2 frames or the navigator is unknown.
Track process(const Recording& rec, const Method& method, const legacy::Params& params, std::size_t cal_points,
              double threshold_mps2, const NavigatorAids& aids = {});

/// The report's threshold, m/s^2 (5.2.4).
inline constexpr double kReportThreshold_mps2 = 0.15;

}  // namespace memsnav::experiment
