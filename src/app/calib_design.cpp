#include "memsnav/app/calib_design.hpp"

#include "memsnav/app/request.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sensor/analog.hpp"

namespace memsnav::app {

RnullResult calib_rnull(const RnullRequest& q) {
  if (q.null0_V == q.null1_V) throw RequestError("null1_V", "equals null0_V: no adjustment needed");
  if (!q.store.empty() && q.serial.empty()) throw RequestError("serial", "required when storing the result");
  RnullResult r;
  r.resistor = calib::null_adjust_resistor(q.null0_V, q.null1_V, q.rout_kohm * 1e3, q.vref_V);
  if (q.store.empty()) return r;
  io::CalibrationRecord cr;
  cr.method = "null-resistor";
  cr.sensor_serial = q.serial;
  cr.parameters = {{"gyro_z_null0_V", q.null0_V}, {"gyro_z_null1_V", q.null1_V}, {"r_null_Mohm", r.resistor.R_ohm * 1e-6},
                   {"r_null_to_supply", r.resistor.to_supply ? 1.0 : 0.0}};
  r.calibration_id = io::CalibrationStore(q.store).save(cr);
  return r;
}

CapacitorResult calib_capacitor(const CapacitorRequest& q) {
  const auto p = io::load_profile(q.profile);
  CapacitorResult r;
  r.profile = p.name;
  r.C_F = calib::capacitor_for_bandwidth_F(p, q.bandwidth_hz);
  const auto& R = p.filter_R_ohm;
  r.R_ohm = R.nominal();
  r.C_F_for_R_max = R.has_max() ? sensor::rc_capacitor_F(R.max, q.bandwidth_hz) : r.C_F;
  r.C_F_for_R_min = R.has_min() ? sensor::rc_capacitor_F(R.min, q.bandwidth_hz) : r.C_F;
  r.within_allowed_range = p.filter_C_F_range.within(r.C_F);
  return r;
}

NyquistResult calib_nyquist(const NyquistRequest& q) {
  NyquistResult r;
  if (!q.profile.empty()) {
    const auto p = io::load_profile(q.profile);
    const double C = q.C_uF > 0 ? q.C_uF * 1e-6 : p.default_C_F;
    if (!(C > 0)) throw RequestError("C_uF", "the profile has no default capacitor; give one");
    if (!(q.rate_hz > 0)) throw RequestError("rate_hz", "required with a profile");
    r.checks.push_back(calib::nyquist_check(p, C, q.rate_hz));
  } else {
    const auto tb = io::load_testbed(q.testbed.empty() ? "testbed-2007" : q.testbed);
    r.checks = calib::nyquist_check(tb, q.rate_hz > 0 ? q.rate_hz : sensor::kNaN);
  }
  for (const auto& k : r.checks) r.warning = r.warning || !k.ok;
  return r;
}

}  // namespace memsnav::app
