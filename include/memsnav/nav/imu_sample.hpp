#pragma once
// The SI IMU sample and the one conversion stage that produces it. Every navigator consumes ImuSample;
// ImuConverter is the only place in memsnav where ADC counts or volts become physical units (a
// channel already in physical units, e.g. gyro_z_dps or acc_x_g, is scaled through the unit table of
// core/sample.hpp). Frames: body b is FRD (docs/conventions.md); w_ib_b is positive clockwise about z
// down, as the ADXRS150 reports.
//
// Counts -> SI, per analog axis (report 5.2.3-5.2.4, the formulas of the legacy pipeline):
//   counts = value * counts_per_unit        (counts as is; V: 1/vpc; mV: 1e-3/vpc; vpc = vref/(2^bits-1))
//   u      = counts * vpc - zero_V          [V]    (zero_V: zero-input output of the calibration in force)
//   f      = u / sf_V_per_g * 9.80665       [m/s^2]
//   w      = deg_to_rad(u / sf_V_per_dps)   [rad/s]
// SI channels: value converted to m/s^2 or rad/s, then the calibration's SI bias subtracted.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "memsnav/core/sample.hpp"
#include "memsnav/legacy/pipeline.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::nav {

/// Which sensor axes a sample carries (bit mask). The report's unit has acc x, acc y and gyro z.
enum Axis : std::uint8_t {
  kAccX = 1U << 0, kAccY = 1U << 1, kAccZ = 1U << 2,
  kGyroX = 1U << 3, kGyroY = 1U << 4, kGyroZ = 1U << 5,
};
using AxisMask = std::uint8_t;
/// The report's test bed: ADXL203 x/y and the ADXRS150 yaw gyro.
inline constexpr AxisMask kPlanarAxes = kAccX | kAccY | kGyroZ;

/// One IMU sample in SI, calibration in force removed. Absent axes hold 0 (see present).
struct ImuSample {
  std::int64_t t_ns = 0;                                 ///< sample time, ns
  Eigen::Vector3d w_ib_b = Eigen::Vector3d::Zero();      ///< angular rate, rad/s, body FRD
  Eigen::Vector3d f_ib_b = Eigen::Vector3d::Zero();      ///< specific force, m/s^2, body FRD
  std::optional<Eigen::Vector3d> dtheta_b;               ///< angle increment since the last sample, rad
  std::optional<Eigen::Vector3d> dv_b;                   ///< velocity increment since the last sample, m/s
  std::array<bool, 3> acc_clipped{};                     ///< axis saturated at acquisition (not trustworthy)
  std::array<bool, 3> gyro_clipped{};
  std::optional<double> temperature_K;                   ///< sensor temperature, K
  std::optional<Eigen::Vector3d> m_b;                    ///< magnetic field, T, body FRD (magnetometer)
  AxisMask present = 0;                                  ///< axes the recording carries
  /// ADC counts behind each analog axis (NaN when the channel is in physical units). Kept so that a
  /// navigator reproducing the report's counts arithmetic bit for bit (legacy) can use them.
  Eigen::Vector3d acc_counts = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d gyro_counts = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());

  bool has(AxisMask axes) const { return (present & axes) == axes; }
};

/// ADC and analog sensitivities of a front end, in the report's units (the legacy pipeline's numbers,
/// so that both paths do the same arithmetic).
struct FrontEnd {
  int adc_bits = 10;                                            ///< counts 0 .. 2^bits - 1
  double vref_V = 5.0;                                          ///< ADC full scale, V
  Eigen::Vector3d acc_sf_V_per_g = Eigen::Vector3d::Ones();     ///< per axis, V/g
  Eigen::Vector3d gyro_sf_V_per_dps = Eigen::Vector3d::Constant(0.0125);  ///< per axis, V/(deg/s)
  /// vref / (2^bits - 1), V per count.
  double volts_per_count() const;
  /// Throws std::invalid_argument unless 1 <= bits <= 31, vref > 0, sensitivities finite and non-zero.
  void validate() const;
};
/// The pipeline constants (bits, vref, x/y accelerometer and gyro sensitivities; z copies x).
FrontEnd front_end(const legacy::Params& p);
/// From a test-bed profile (through legacy::params_from_testbed: typical sensitivities).
FrontEnd front_end(const sensor::TestBedConfig& tb);

/// Volts of an analog channel value: counts * vpc, V as is, mV * 1e-3. Throws std::invalid_argument for
/// any other unit. For code that works in volts (spec-check, calibration fits): the same arithmetic as
/// ImuConverter.
double to_volts(Unit unit, double value, const FrontEnd& front_end);
/// SI value (m/s^2, rad/s) of a channel in physical units (g, mps2, dps, radps); nullopt for other units.
std::optional<double> to_si(Unit unit, double value);

/// The calibration in force: zero-input outputs of analog axes (V) and biases of SI axes.
struct ImuCalibration {
  Eigen::Vector3d acc_zero_V = Eigen::Vector3d::Zero();     ///< V (report cal.txt: accel X, Y)
  Eigen::Vector3d gyro_zero_V = Eigen::Vector3d::Zero();    ///< V (report cal.txt: gyro, on z)
  Eigen::Vector3d acc_bias_mps2 = Eigen::Vector3d::Zero();  ///< m/s^2, for channels in physical units
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();///< rad/s, for channels in physical units
};
/// The report's three-channel bias (V) as a calibration, and back.
ImuCalibration calibration_from(const legacy::Bias& b);
legacy::Bias legacy_bias(const ImuCalibration& c);

/// The conversion stage: Frame (with its Layout) -> ImuSample. Channels found by name: acc_{x,y,z}_UNIT,
/// gyro_{x,y,z}_UNIT, temp_degC / temp_K, mag_{x,y,z}_UNIT (uT, gauss or T: ImuSample::m_b in tesla,
/// body FRD like the other triads, set only when all three axes are present); per axis counts are
/// preferred, then V, mV, then physical units (g, mps2 / dps, radps).
class ImuConverter {
 public:
  /// `where` names the source in errors. Throws std::invalid_argument for an invalid front end.
  ImuConverter(const Layout& layout, const FrontEnd& front_end, std::string where);

  /// Throws InputError(where, 0, field, ...) unless every axis in `axes` is present; with
  /// analog_only, each must also be an analog channel (counts, V or mV). field names the missing
  /// channel ("gyro_z_counts"); the message lists the available channels.
  void require(AxisMask axes, bool analog_only) const;

  void set_calibration(const ImuCalibration& c) { cal_ = c; }
  const ImuCalibration& calibration() const { return cal_; }
  const FrontEnd& front_end() const { return fe_; }
  AxisMask present() const { return present_; }
  /// True when the layout has a full magnetometer triad (mag_x/y/z in uT, gauss or T).
  bool has_mag() const { return mag_[0] && mag_[1] && mag_[2]; }
  /// Axes whose channel is analog (counts, V or mV).
  AxisMask analog() const { return analog_; }
  /// Frame channel index of an axis (0 = acc x ... 5 = gyro z), or nullopt.
  std::optional<std::size_t> channel(std::size_t axis) const { return ch_[axis]; }

  /// Convert one frame (pure: no state).
  ImuSample convert(const Frame& f) const;
  void convert(const Frame& f, ImuSample& out) const;

 private:
  FrontEnd fe_;
  std::string where_;
  std::vector<std::string> names_;       // channel names, for errors
  std::array<std::optional<std::size_t>, 6> ch_{};
  std::array<Unit, 6> unit_{};
  std::array<double, 6> counts_per_unit_{};  // analog axes
  std::array<double, 6> si_factor_{}, si_offset_{};  // axes in physical units: SI = factor * v + offset
  std::optional<std::size_t> temp_;
  Unit temp_unit_ = Unit::degC;
  double temp_factor_ = 1.0, temp_offset_ = 0.0;  // K = factor * v + offset
  std::array<std::optional<std::size_t>, 3> mag_{};
  std::array<double, 3> mag_T_per_unit_{};
  AxisMask present_ = 0;
  AxisMask analog_ = 0;
  ImuCalibration cal_{};
};

}  // namespace memsnav::nav
