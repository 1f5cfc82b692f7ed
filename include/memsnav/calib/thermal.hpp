#pragma once
// Temperature compensation of bias and sensitivity (report 4.5.3 / 6.7.6: use the gyro's own TEMP
// output as the thermometer). Model, with x = (T - T_ref) / T_half (dimensionless, |x| <= 1 over the
// fitted span; T_half = half the temperature span, K):
//     y = sum_k b_k x^k + u * sum_k s_k x^k         y output units, u the applied input (SI; 0 when static)
// Fitted by linear least squares. compensate() inverts it: u = (y - b(T)) / s(T).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::calib {

/// TEMP pin voltage (V) -> temperature (K): T = T_ref + (V - V_at_ref) / scale.
double temperature_from_volts(const sensor::TemperatureSensor& ts, double V);

struct ThermalOptions {
  int bias_order = 2;            ///< polynomial order of the bias, 0..6
  int sf_order = 1;              ///< polynomial order of the sensitivity (used only when inputs vary)
  double min_span_K = 5.0;       ///< K; a narrower sweep cannot determine the polynomial -> InputError
  std::size_t min_points_per_coeff = 3;  ///< samples needed per fitted coefficient
  std::string source_name = "<thermal>";
};

struct ThermalFit {
  int bias_order = 0, sf_order = -1;  ///< sf_order -1: sensitivity not fitted (static sweep)
  double T_ref_K = 0.0, T_half_K = 1.0;
  double T_min_K = 0.0, T_max_K = 0.0;
  Eigen::VectorXd bias_coeffs;  ///< output units, in powers of x
  Eigen::VectorXd sf_coeffs;    ///< output units per input unit; empty when not fitted
  double rms_before = 0.0;      ///< output units: residual of a temperature-independent (order 0) model
  double rms_after = 0.0;       ///< output units: residual of the polynomial model
  double max_before = 0.0, max_after = 0.0;
  double bias_at(double T_K) const;            ///< output units
  double sf_at(double T_K) const;              ///< output units per input unit (NaN when not fitted)
  /// Input estimate from output y at temperature T_K (needs sf; for a bias-only fit pass the constant
  /// sensitivity to use).
  double compensate(double y, double T_K, double sf_if_not_fitted = 1.0) const;
};

/// Fit from per-sample temperature (K), applied input (SI units, e.g. rad/s; all zero for a static
/// sweep) and output (V or counts). Throws InputError when the span is below min_span_K, points are
/// too few, or values are non-finite (dRonin #1854 produced NaN coefficients instead).
ThermalFit fit_thermal(const std::vector<double>& T_K, const std::vector<double>& input,
                       const std::vector<double>& output, const ThermalOptions& options = {});

}  // namespace memsnav::calib
