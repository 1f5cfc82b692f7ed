#pragma once
// Jobs `calib rnull`, `calib capacitor`, `calib nyquist`: the report's design helpers (6.2, 6.7.4) —
// the gyro null-adjust resistor, the output capacitor for a wanted bandwidth, and the aliasing check.
#include <string>
#include <vector>

#include "memsnav/calib/basic.hpp"

namespace memsnav::app {

struct RnullRequest {
  double null0_V = 0.0;     ///< V, measured null without adjustment
  double null1_V = 2.5;     ///< V, wanted null
  double rout_kohm = 180.0; ///< kohm, R_OUT
  double vref_V = 2.5;      ///< V, reference in the formula
  std::string store, serial;
};
struct RnullResult {
  calib::NullResistor resistor;
  std::string calibration_id;
};
/// RequestError("null1_V") when equal to null0_V; ("serial") when storing without one.
RnullResult calib_rnull(const RnullRequest& request);

struct CapacitorRequest {
  std::string profile;        ///< sensor profile name or .yaml path
  double bandwidth_hz = 0.0;  ///< Hz, wanted -3 dB bandwidth
};
struct CapacitorResult {
  std::string profile;
  double R_ohm = 0.0;                          ///< ohm, typical filter R
  double C_F = 0.0;                            ///< F, for the typical R
  double C_F_for_R_max = 0.0, C_F_for_R_min = 0.0;  ///< F, over the R tolerance
  bool within_allowed_range = true;            ///< inside the data sheet's capacitor range
};
CapacitorResult calib_capacitor(const CapacitorRequest& request);

struct NyquistRequest {
  std::string testbed;      ///< test bed (both sensors with their capacitors); default testbed-2007
  std::string profile;      ///< one sensor instead of a test bed
  double C_uF = 0.0;        ///< uF, fitted capacitor with profile (0 = its eval-board C)
  double rate_hz = 0.0;     ///< Hz, sampling rate (0 = 1 / the test bed's sample interval)
};
struct NyquistResult {
  std::vector<calib::NyquistCheck> checks;
  bool warning = false;     ///< some sensor's bandwidth exceeds fs/2
};
/// RequestError("C_uF") when the profile has no default capacitor, ("rate_hz") missing with profile.
NyquistResult calib_nyquist(const NyquistRequest& request);

}  // namespace memsnav::app
