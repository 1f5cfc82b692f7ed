#pragma once
// Calibration exactly as the 2007 report does it (5.2.1, 5.3, 6.2, 6.7): bias by averaging the first N
// still samples (gyro first, then the accelerometers), gyro sensitivity from a rate-table recording, the
// null-adjust resistor, the bandwidth capacitor and the Nyquist check. The +-1 g tumble formula is
// calib::tumble_axis (tumble.hpp), shared with the multi-axis tumble.
// Pure functions; units in names (V, V/g, ohm, F, Hz); inputs in volts unless stated.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::calib {

/// Half-open frame index range [begin, end).
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t size() const { return end - begin; }
};

/// Mean and sample standard deviation of one channel over a window.
struct ChannelBias {
  std::string channel;        ///< channel name in the layout, e.g. "gyro_z_counts"
  double mean = 0.0;          ///< in the channel's unit (counts, V, ...)
  double stddev = 0.0;        ///< sample std (N-1), channel unit; 0 for N = 1
  double mean_V = sensor::kNaN; ///< the mean in volts (counts converted with the ADC), NaN if not a voltage
  IndexRange used;            ///< frames averaged
  std::size_t saturated = 0;  ///< frames in the window flagged saturated on this channel
};

/// The report's step 1 result: the three biases and the windows used.
struct ReportBias {
  ChannelBias gyro;
  ChannelBias acc_x;
  ChannelBias acc_y;
};

/// Channel names of the report's test bed (conventions: acc_x_counts, acc_y_counts, gyro_z_counts).
struct BiasChannels {
  std::string gyro = "gyro_z_counts";
  std::string acc_x = "acc_x_counts";
  std::string acc_y = "acc_y_counts";
};

/// Average one channel over frames[range]; counts are converted to volts with `adc` for mean_V
/// (a channel in V or mV gets mean_V directly). Throws std::invalid_argument if the channel is missing
/// or the range is empty or beyond the frames.
ChannelBias average_channel(std::span<const Frame> frames, const Layout& layout, const std::string& channel,
                            IndexRange range, const sensor::AdcConfig& adc = {});

/// Step 1 as in 5.2.1/5.3: the gyro is averaged over frames [0, N), then the accelerometers over the
/// next N frames [N, 2N) (the unit is still for both). With sequential = false all three use [0, N).
/// Throws std::invalid_argument when fewer than 2N (N) frames are available or n_points < 1.
ReportBias report_bias(std::span<const Frame> frames, const Layout& layout, int n_points = 50,
                       bool sequential = true, const BiasChannels& channels = {}, const sensor::AdcConfig& adc = {});

/// Report 6.7.5: gyro sensitivity from a still and a rotating recording at a known rate:
/// S = (V_rot - V_still) / rate. Returns V per (rad/s); Table 13 gives 11.687 mV/deg/s.
/// Throws std::invalid_argument for a zero rate.
double gyro_sensitivity_V_per_radps(double v_still_V, double v_rotating_V, double rate_radps);

/// Report 6.7.4 null-adjust resistor: R_NULL = V_ref * R_OUT / (V_NULL0 - V_NULL1), with
/// V_ref = 2.5 V and R_OUT = 180 kOhm by default. The resistor goes from SUMJ to the supply when the
/// null must decrease (V_NULL1 < V_NULL0), to ground when it must increase.
struct NullResistor {
  double R_ohm = 0.0;         ///< magnitude of R_NULL, ohm
  bool to_supply = false;     ///< true: connect to Vs (null decreases); false: to ground (null increases)
};
NullResistor null_adjust_resistor(double v_null0_V, double v_null1_V, double R_out_ohm = 180e3,
                                  double v_ref_V = 2.5);

/// Report 6.2 bandwidth capacitor for a wanted bandwidth with the profile's typical R: C = 1/(2 pi R f).
double capacitor_for_bandwidth_F(const sensor::AnalogSensorProfile& p, double f_hz);

/// Report 6.2 aliasing check: the sensor bandwidth must not exceed half the sampling rate.
struct NyquistCheck {
  std::string sensor;                  ///< profile name
  double capacitor_F = sensor::kNaN;   ///< fitted capacitor, F
  double bandwidth_hz = 0.0;           ///< with the typical R
  double bandwidth_worst_hz = 0.0;     ///< with the smallest R of the data sheet (highest bandwidth)
  double sample_rate_hz = 0.0;
  double nyquist_hz = 0.0;             ///< sample_rate / 2
  bool ok = true;                      ///< bandwidth_hz <= nyquist_hz (the report's criterion)
  bool ok_worst_case = true;           ///< bandwidth_worst_hz <= nyquist_hz
  double gain_at_nyquist = 0.0;        ///< |H| of the one-pole filter at fs/2 (still > 0: some aliasing remains)
  double aliased_noise_fraction = 0.0; ///< share of the filtered white-noise power above fs/2
  std::string message;                 ///< one-line verdict with numbers and units
};
/// Check one sensor fitted with capacitor C_F sampled at sample_rate_hz. Throws for bad numbers.
NyquistCheck nyquist_check(const sensor::AnalogSensorProfile& p, double C_F, double sample_rate_hz);
/// Check both sensors of a test bed at sample_rate_hz (NaN = 1 / sample_interval_s).
std::vector<NyquistCheck> nyquist_check(const sensor::TestBedConfig& tb, double sample_rate_hz = sensor::kNaN);

}  // namespace memsnav::calib
