#include "memsnav/calib/basic.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "memsnav/core/units.hpp"
#include "memsnav/sensor/adc.hpp"
#include "memsnav/sensor/analog.hpp"

namespace memsnav::calib {

ChannelBias average_channel(std::span<const Frame> frames, const Layout& layout, const std::string& channel,
                            IndexRange range, const sensor::AdcConfig& adc) {
  const auto idx = layout.find(channel);
  if (!idx) throw std::invalid_argument("channel '" + channel + "' not in the recording");
  if (range.begin >= range.end || range.end > frames.size())
    throw std::invalid_argument("averaging window [" + std::to_string(range.begin) + ", " + std::to_string(range.end) +
                                ") needs " + std::to_string(range.end) + " frames, recording has " +
                                std::to_string(frames.size()));
  ChannelBias b;
  b.channel = channel;
  b.used = range;
  // Two-pass mean/std: exact enough for any window length, no cancellation.
  double sum = 0.0;
  for (std::size_t i = range.begin; i < range.end; ++i) {
    sum += frames[i].value[*idx];
    if (frames[i].is_saturated(*idx)) ++b.saturated;
  }
  const double n = static_cast<double>(range.size());
  b.mean = sum / n;
  double ss = 0.0;
  for (std::size_t i = range.begin; i < range.end; ++i) {
    const double d = frames[i].value[*idx] - b.mean;
    ss += d * d;
  }
  b.stddev = range.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  switch (layout.channels[*idx].unit) {
    case Unit::counts: b.mean_V = sensor::counts_to_volts(adc, b.mean); break;
    case Unit::V: b.mean_V = b.mean; break;
    case Unit::mV: b.mean_V = units::mV_to_V(b.mean); break;
    default: break;
  }
  return b;
}

ReportBias report_bias(std::span<const Frame> frames, const Layout& layout, int n_points, bool sequential,
                       const BiasChannels& ch, const sensor::AdcConfig& adc) {
  if (n_points < 1) throw std::invalid_argument("calibration points must be >= 1");
  const auto n = static_cast<std::size_t>(n_points);
  const IndexRange gyro_win{0, n};
  const IndexRange acc_win = sequential ? IndexRange{n, 2 * n} : IndexRange{0, n};
  if (frames.size() < acc_win.end)
    throw std::invalid_argument("bias calibration needs " + std::to_string(acc_win.end) + " still frames (" +
                                std::to_string(n_points) + (sequential ? " for the gyro, then as many for the accelerometers" : "") +
                                "), recording has " + std::to_string(frames.size()));
  ReportBias r;
  r.gyro = average_channel(frames, layout, ch.gyro, gyro_win, adc);
  r.acc_x = average_channel(frames, layout, ch.acc_x, acc_win, adc);
  r.acc_y = average_channel(frames, layout, ch.acc_y, acc_win, adc);
  return r;
}

double gyro_sensitivity_V_per_radps(double v_still_V, double v_rotating_V, double rate_radps) {
  if (!std::isfinite(rate_radps) || rate_radps == 0.0)
    throw std::invalid_argument("gyro sensitivity: the table rate must be finite and non-zero");
  if (!std::isfinite(v_still_V) || !std::isfinite(v_rotating_V))
    throw std::invalid_argument("gyro sensitivity: voltages must be finite");
  return (v_rotating_V - v_still_V) / rate_radps;
}

NullResistor null_adjust_resistor(double v_null0_V, double v_null1_V, double R_out_ohm, double v_ref_V) {
  if (!std::isfinite(v_null0_V) || !std::isfinite(v_null1_V) || v_null0_V == v_null1_V)
    throw std::invalid_argument("R_NULL: V_NULL0 and V_NULL1 must be finite and differ");
  if (!(R_out_ohm > 0.0) || !(v_ref_V > 0.0)) throw std::invalid_argument("R_NULL: R_OUT and V_ref must be > 0");
  const double r = v_ref_V * R_out_ohm / (v_null0_V - v_null1_V);
  return NullResistor{std::fabs(r), v_null1_V < v_null0_V};
}

double capacitor_for_bandwidth_F(const sensor::AnalogSensorProfile& p, double f_hz) {
  return sensor::rc_capacitor_F(p.filter_R_ohm.nominal(), f_hz);
}

NyquistCheck nyquist_check(const sensor::AnalogSensorProfile& p, double C_F, double sample_rate_hz) {
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz))
    throw std::invalid_argument("nyquist_check: sample rate must be > 0");
  NyquistCheck c;
  c.sensor = p.name;
  c.capacitor_F = C_F;
  c.bandwidth_hz = sensor::rc_bandwidth_hz(p.filter_R_ohm.nominal(), C_F);
  const double R_min = p.filter_R_ohm.has_min() ? p.filter_R_ohm.min : p.filter_R_ohm.nominal();
  c.bandwidth_worst_hz = sensor::rc_bandwidth_hz(R_min, C_F);
  c.sample_rate_hz = sample_rate_hz;
  c.nyquist_hz = sample_rate_hz / 2.0;
  c.ok = c.bandwidth_hz <= c.nyquist_hz;
  c.ok_worst_case = c.bandwidth_worst_hz <= c.nyquist_hz;
  c.gain_at_nyquist = sensor::rc_gain(c.bandwidth_hz, c.nyquist_hz);
  c.aliased_noise_fraction = sensor::rc_noise_fraction_above(c.bandwidth_hz, c.nyquist_hz);
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%s: bandwidth %.4g Hz (C = %.4g uF, worst case %.4g Hz) %s fs/2 = %.4g Hz; %.1f %% of the "
                "filtered noise power lies above fs/2 and aliases",
                p.name.c_str(), c.bandwidth_hz, C_F * 1e6, c.bandwidth_worst_hz,
                c.ok ? "<=" : "EXCEEDS", c.nyquist_hz, 100.0 * c.aliased_noise_fraction);
  c.message = buf;
  if (!c.ok) c.message = "WARNING aliasing: " + c.message;
  return c;
}

std::vector<NyquistCheck> nyquist_check(const sensor::TestBedConfig& tb, double sample_rate_hz) {
  const double fs = std::isnan(sample_rate_hz) ? 1.0 / tb.sample_interval_s : sample_rate_hz;
  return {nyquist_check(tb.accelerometer, tb.accel_C_F, fs), nyquist_check(tb.gyroscope, tb.gyro_C_F, fs)};
}

}  // namespace memsnav::calib
