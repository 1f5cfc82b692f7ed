#pragma once
// Rate-table calibration of a single-axis gyro: plateau detection in a recording taken at a sequence of
// commanded rates, sensitivity by least squares, +/- asymmetry (separate scale factors for positive and
// negative rates), linearity residuals in % of full scale and, when the specific force along the
// sensitive axis (or any axis) is known per plateau, the g-sensitivity.
//   model: y = bias + SF * rate [+ G * f]      y output units (V or counts), rate rad/s, f m/s^2
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "memsnav/calib/static_detect.hpp"

namespace memsnav::calib {

struct PlateauOptions {
  double window_s = 1.0;              ///< s, sliding standard-deviation window
  double threshold_multiplier = 3.0;  ///< plateau while window std < multiplier x noise floor
  double noise_floor = 0.0;           ///< output units; 0 = the 20th percentile of the window std
  double min_duration_s = 3.0;        ///< s, shortest plateau kept
  double trim_s = 0.5;                ///< s, dropped from both ends of a plateau
  double merge_tolerance = 0.0;       ///< output units; adjacent plateaus whose means differ less are merged
                                      ///< (0 = 5 x noise floor)
  std::string source_name = "<rate-table>";
};

struct RatePlateau {
  SampleInterval interval;
  double t_begin_s = 0.0, t_end_s = 0.0;  ///< s
  double mean = 0.0;                       ///< output units
  double std = 0.0;                        ///< output units, sample standard deviation
  double rate_radps = std::numeric_limits<double>::quiet_NaN();  ///< commanded rate once assigned
};

/// Find plateaus (constant output) in y(t). Throws InputError on bad timestamps / too-short data.
std::vector<RatePlateau> detect_rate_plateaus(const std::vector<double>& t_s, const std::vector<double>& y,
                                              const PlateauOptions& options = {});

/// Assign commanded rates: with a list (rad/s, in plateau order; count must match -> else InputError
/// listing what was detected), or without one from a nominal sensitivity (output units per rad/s) by
/// rounding (mean - zero-rate mean) / nominal to multiples of rate_step_radps (the plateau whose mean is
/// closest to zero_output is the zero-rate one).
void assign_rates(std::vector<RatePlateau>& plateaus, const std::vector<double>& commanded_radps,
                  const std::string& source = "<rate-table>");
void assign_rates_nominal(std::vector<RatePlateau>& plateaus, double nominal_sf_per_radps, double rate_step_radps,
                          double zero_output, const std::string& source = "<rate-table>");

struct RateTableResult {
  double sf_per_radps = 0.0;      ///< output units per rad/s (all plateaus)
  double bias = 0.0;              ///< output units at zero rate
  double sf_pos_per_radps = std::numeric_limits<double>::quiet_NaN();  ///< from rate >= 0 plateaus
  double sf_neg_per_radps = std::numeric_limits<double>::quiet_NaN();  ///< from rate <= 0 plateaus
  double asymmetry_pct = std::numeric_limits<double>::quiet_NaN();     ///< (SF+ - SF-) / SF x 100
  bool has_g = false;
  double g_sensitivity_per_mps2 = 0.0;          ///< output units per m/s^2
  double g_sensitivity_radps_per_mps2 = 0.0;    ///< rad/s per m/s^2 (= G / SF)
  double full_scale_radps = 0.0;                ///< rad/s used for % FS
  std::vector<double> rate_radps, output, residual;  ///< per plateau (residual in output units)
  std::vector<double> linearity_pct_fs;        ///< residual / (SF * FS) x 100
  double max_nonlinearity_pct_fs = 0.0;
  double rms_residual = 0.0;                   ///< output units
};

/// Fit from per-plateau (rate rad/s, mean output) pairs; f_mps2 empty or one value per plateau.
/// full_scale_radps <= 0 -> max |rate|. Two distinct rates suffice for SF and bias (the report's Table
/// 13 two-point test); asymmetry (joint fit b + SF+ r+ + SF- r- [+ G f]) needs positive and negative
/// rates and more plateaus than unknowns;
/// g-sensitivity needs f not proportional to rate or constant. Otherwise InputError.
RateTableResult fit_rate_table(const std::vector<double>& rate_radps, const std::vector<double>& output,
                               const std::vector<double>& f_mps2 = {}, double full_scale_radps = 0.0,
                               const std::string& source = "<rate-table>");

}  // namespace memsnav::calib
