// The `psd` job: read the channel, cut it at gaps, convert to SI by the profile, Welch PSD pooled over
// the pieces, noise density in the band, datasheet and quantisation references.
#include "memsnav/app/psd.hpp"

#include <cmath>
#include <fmt/format.h>

#include "clock.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::app {
namespace {

void check_request(const PsdRequest& q) {
  if (q.file.empty()) throw RequestError("file", "no input file");
  if (q.rate_hz && (!(*q.rate_hz > 0.0) || !std::isfinite(*q.rate_hz)))
    throw RequestError("rate_hz", "sample rate must be a positive number of Hz");
  if (q.max_gap_s && (!(*q.max_gap_s > 0.0) || !std::isfinite(*q.max_gap_s)))
    throw RequestError("max_gap_s", fmt::format("must be a positive number of seconds, got {:g}", *q.max_gap_s));
  if (q.filter_fc_hz && (!(*q.filter_fc_hz > 0.0) || !std::isfinite(*q.filter_fc_hz)))
    throw RequestError("filter_fc_hz", "must be a positive number of Hz");
  if (!(q.overlap >= 0.0 && q.overlap < 1.0)) throw RequestError("overlap", "must be in [0, 1)");
  if (q.band_hz && !(q.band_hz->first >= 0.0 && q.band_hz->second > q.band_hz->first && std::isfinite(q.band_hz->second)))
    throw RequestError("band_hz", "band needs 0 <= F1 < F2 (Hz)");
  if (!q.unit.empty() && !io::allan_unit("", q.unit))
    throw RequestError("unit", "unknown unit '" + q.unit + "' (dps, radps, g, mg, mps2, counts, V, mV)");
}

}  // namespace

PsdResult psd(const PsdRequest& q) {
  check_request(q);
  PsdResult r;
  io::SeriesReadOptions so;
  so.channel = q.channel;
  so.rate_hz = q.rate_hz;
  so.time_column = q.time_column;
  so.unit = q.unit;
  so.max_gap_s = q.max_gap_s;
  so.time_policy = q.time_policy;
  so.skip_rows = q.skip_rows;
  std::optional<sensor::AdcConfig> adc;
  double fc = 0.0;
  if (!q.profile.empty()) {
    if (io::profile_type(q.profile) == "testbed") {
      const auto tb = io::load_testbed(q.profile);
      const auto qty = channel_quantity(q.channel, unit_from_channel_name(q.channel).value_or(Unit::unitless));
      if (qty != Quantity::acceleration && qty != Quantity::angular_rate)
        throw RequestError("channel", "with a test bed, name an acc_* or gyro_* channel so its sensor is known (got '" +
                                          q.channel + "')");
      const bool acc = qty == Quantity::acceleration;
      r.sensor = acc ? tb.accelerometer : tb.gyroscope;
      adc = tb.adc;
      so.adc_bits = tb.adc.bits;
      const double C = acc ? tb.accel_C_F : tb.gyro_C_F;
      const double R = r.sensor->filter_R_ohm.nominal();
      if (C > 0.0 && R > 0.0) {
        fc = 1.0 / (2.0 * units::kPi * R * C);
        r.filter_note = fmt::format("RC filter R {:.0f} kOhm x C {:.3g} uF -> fc {:.3f} Hz ({})", R * 1e-3, C * 1e6, fc, tb.name);
      }
    } else {
      r.sensor = io::load_profile(q.profile);
    }
  }
  if (q.filter_fc_hz) {
    fc = *q.filter_fc_hz;
    r.filter_note = fmt::format("RC filter fc {:.3f} Hz as given", fc);
  }
  const io::Series s = io::read_series(q.file, so);
  r.clipped = s.clipped;
  if (s.clipped > 0)
    r.notes.push_back(fmt::format("{} of {} samples clipped (at an ADC rail or flagged saturated); they are in the "
                                  "spectrum", s.clipped, s.values.size()));
  const detail::Pieces pieces = detail::cut_at_gaps(s);
  r.file = s.file;
  r.channel = s.channel;
  r.unit_suffix = s.unit_suffix;
  r.quantity = s.quantity;
  r.rate_hz = pieces.rate_hz;
  r.rate_note = pieces.rate_note;
  r.gaps = pieces.gaps;
  if (!s.retime_note.empty()) r.notes.push_back(s.retime_note);
  for (const auto& g : r.gaps)
    r.notes.push_back(fmt::format("gap: {:.6g} s without samples before t = {:.6f} s (line {}): no segment spans it",
                                  g.dt_s, g.t_s, g.line));
  const std::optional<double> k = io::si_scale(s, r.sensor ? &*r.sensor : nullptr, adc, r.conversion);
  const bool acc = s.quantity == Quantity::acceleration;
  const bool gyro = s.quantity == Quantity::angular_rate;
  std::vector<double> x(s.values.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = s.values[i] * k.value_or(1.0);

  std::size_t longest = 0;
  for (const auto& [b, e] : pieces.ranges) longest = std::max(longest, e - b);
  spectral::WelchOptions& wo = r.welch;
  wo.overlap = q.overlap;
  wo.window = q.window;
  wo.detrend = q.detrend;
  if (q.segment > 0) {
    wo.segment_length = q.segment;
  } else {
    std::size_t seg = 8;
    while (seg * 2 <= longest / 8 && seg < 4096) seg *= 2;
    wo.segment_length = seg;
  }
  if (longest < 16)
    throw InputError(s.file, 0, s.channel,
                     pieces.gaps.empty() ? "too few samples for a spectrum (need >= 16)"
                                         : "no piece between gaps has the 16 samples a spectrum needs");
  if (wo.segment_length < 8 || wo.segment_length > longest)
    throw RequestError("segment", fmt::format("segment must be 8..{} samples", longest));
  r.psd = detail::pooled_welch(x, pieces, r.rate_hz, wo, r.samples, r.notes);

  // Default band: one decade, 1-10 % of the rate: above the drift, below anti-alias filters and resonances.
  const std::pair<double, double> band = q.band_hz.value_or(std::make_pair(0.01 * r.rate_hz, 0.1 * r.rate_hz));
  r.filter_fc_hz = q.filter_correction ? fc : 0.0;
  try {
    r.density = spectral::noise_density(r.psd, band.first, band.second, r.filter_fc_hz, true);
  } catch (const std::invalid_argument&) {
    throw InputError(s.file, 0, s.channel,
                     fmt::format("no frequency bin in the band {:.4g}..{:.4g} Hz (resolution {:.4g} Hz, Nyquist {:.4g} Hz)",
                                 band.first, band.second, r.psd.resolution_hz(), 0.5 * r.rate_hz));
  }
  r.si = k.has_value() && (acc || gyro);
  r.display_factor = r.si ? (acc ? units::mps2_to_ug(1.0) : units::radps_to_dps(1.0)) : 1.0;
  r.display_unit = r.si ? (acc ? "ug/sqrt(Hz)" : "deg/s/sqrt(Hz)")
                        : ("(" + (s.unit_suffix.empty() ? std::string("unit") : s.unit_suffix) + ")/sqrt(Hz)");
  r.si_unit = r.si ? (acc ? "m/s^2/sqrt(Hz)" : "rad/s/sqrt(Hz)") : r.display_unit;
  if (r.sensor && r.si) r.datasheet_density = r.sensor->noise_density_si_per_sqrt_hz;
  if (adc && r.si && s.unit_suffix == "counts") r.quantisation_floor = *k / std::sqrt(6.0 * r.rate_hz);  // k: SI per count
  r.psd_integral = spectral::band_power(r.psd, 0.0, 0.5 * r.rate_hz);
  return r;
}

}  // namespace memsnav::app
