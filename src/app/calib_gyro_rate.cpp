#include "memsnav/app/calib_gyro_rate.hpp"

#include <cmath>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/calib/basic.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::app {

GyroRateResult calib_gyro_rate(const GyroRateRequest& q) {
  if (q.rate_dps == 0.0 || !std::isfinite(q.rate_dps)) throw RequestError("rate_dps", "must be non-zero");
  if (q.points < 0) throw RequestError("points", "must be >= 1 (0 = all)");
  if (!q.store.empty() && q.serial.empty()) throw RequestError("serial", "required when storing the result");
  const auto tb = io::load_testbed(q.testbed);
  const auto s = channel_mean(read_channel_recording(q.still, tb, q.channel), q.channel, q.points, tb.adc);
  const auto r = channel_mean(read_channel_recording(q.rotating, tb, q.channel), q.channel, q.points, tb.adc);
  GyroRateResult out;
  out.channel = q.channel;
  out.v_still_V = s.mean_V;
  out.v_rotating_V = r.mean_V;
  out.rate_dps = q.rate_dps;
  out.sensitivity_V_per_radps = calib::gyro_sensitivity_V_per_radps(s.mean_V, r.mean_V, units::dps_to_radps(q.rate_dps));
  out.sensitivity_mV_per_dps = out.sensitivity_V_per_radps * 1e3 * units::kPi / 180.0;
  const double k = 1e3 * units::kPi / 180.0;  // V per rad/s -> mV per deg/s
  const auto& ds = tb.gyroscope.sensitivity_V_per_si;
  out.within_datasheet = ds.within(out.sensitivity_V_per_radps);
  out.datasheet_min_mV_per_dps = ds.min * k;
  out.datasheet_max_mV_per_dps = ds.max * k;
  if (q.store.empty()) return out;
  const std::string ax = axis_of(q.channel);
  io::CalibrationRecord cr;
  cr.profile = tb.name;
  cr.method = "gyro-rate";
  cr.sensor_serial = q.serial;
  cr.sources = {io::describe_source(q.still, "still"), io::describe_source(q.rotating, "rotating")};
  cr.parameters = {{ax + "_sf_mV_per_dps", out.sensitivity_mV_per_dps}, {ax + "_null_V", s.mean_V}, {ax + "_rate_dps", q.rate_dps},
                   {ax + "_v_rotating_V", r.mean_V}};
  out.calibration_id = io::CalibrationStore(q.store).save(cr);
  return out;
}

}  // namespace memsnav::app
