#include "memsnav/io/speccheck_recordings.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/io/table_reader.hpp"
#include "memsnav/spectral/welch.hpp"

namespace memsnav::io {
namespace {

using speccheck::MeanEstimate;

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// The channel of `axis` ("x", "y", "z", "temp") in a file: counts preferred, volts accepted.
struct Volts {
  std::vector<double> v;  // V
  double rate_hz = 0.0;
  std::string file;
  bool counts = false;
};

std::optional<Volts> read_volts(const std::string& file, const std::string& base, const sensor::TestBedConfig& tb,
                                bool required) {
  for (const char* suf : {"_counts", "_V"}) {
    const std::string ch = base + suf;
    TableReader probe(file);
    if (!probe.column_index(ch)) continue;
    SeriesReadOptions so;
    so.channel = ch;
    if (std::string(suf) == "_counts") so.adc_bits = tb.adc.bits;
    // Without a time column, use the test bed's nominal interval.
    bool has_t = probe.column_index("t_s").has_value() || probe.column_index("sec").has_value() || probe.meta("rate_hz");
    if (!has_t) so.rate_hz = 1.0 / tb.sample_interval_s;
    Series s = read_series(file, so);
    Volts out;
    out.file = s.file;
    out.rate_hz = s.rate_hz;
    out.counts = std::string(suf) == "_counts";
    const double k = out.counts ? tb.adc.volts_per_count() : 1.0;
    out.v.reserve(s.values.size());
    for (double x : s.values) out.v.push_back(x * k);
    return out;
  }
  if (required) {
    TableReader probe(file);
    throw InputError(probe.file(), 0, base + "_counts", "channel missing (need " + base + "_counts or " + base + "_V)");
  }
  return std::nullopt;
}

std::pair<std::string, std::string> split_key(const std::string& arg, const std::string& option, bool key_required) {
  const auto p = arg.find('=');
  if (p == std::string::npos) {
    if (key_required) throw InputError("<command line>", 0, option, "expected KEY=FILE, got '" + arg + "'");
    return {"", arg};
  }
  return {arg.substr(0, p), arg.substr(p + 1)};
}

double fc_of(const sensor::AnalogSensorProfile& p, double C_F) {
  const double R = p.filter_R_ohm.nominal();
  if (std::isnan(R) || std::isnan(C_F) || !(C_F > 0.0)) return 0.0;
  return 1.0 / (2.0 * units::kPi * R * C_F);
}

}  // namespace

std::pair<double, double> parse_band(const std::string& text, const std::string& option) {
  const auto p = text.find(',');
  if (p == std::string::npos) throw InputError("<command line>", 0, option, "expected F1,F2 in Hz, got '" + text + "'");
  const double f1 = parse_double(text.substr(0, p), "<command line>", 0, option);
  const double f2 = parse_double(text.substr(p + 1), "<command line>", 0, option);
  if (!(f1 >= 0.0 && f2 > f1)) throw InputError("<command line>", 0, option, "band needs 0 <= F1 < F2 (Hz)");
  return {f1, f2};
}

speccheck::SpecMeasurements measure_from_recordings(const sensor::TestBedConfig& tb, const RecordingInputs& in,
                                                    const std::function<void(const std::string&)>& progress) {
  speccheck::SpecMeasurements m;
  m.supply_V = in.supply_V.value_or(tb.supply_V);
  m.title = "recordings, test bed " + tb.name;
  const std::string acc_dev = "accelerometer", gyro_dev = "gyroscope";
  auto note = [&](const std::string& s) {
    if (progress) progress(s);
  };

  std::map<std::string, MeanEstimate> zero;  // axis -> 0 g mean
  if (!in.zero_g.empty()) {
    for (const char* ax : {"x", "y"}) {
      const auto v = read_volts(in.zero_g, std::string("acc_") + ax, tb, true);
      const MeanEstimate e = speccheck::mean_estimate(v->v);
      zero[ax] = e;
      speccheck::ZeroGMeasurement z;
      z.device = acc_dev;
      z.axis = ax[0] == 'x' ? "X" : "Y";
      z.mean_V = e.mean;
      z.conf_V = e.half_width_95;
      z.min_V = e.min;
      z.max_V = e.max;
      z.samples = e.n;
      z.source = v->file;
      m.zero_g.push_back(z);
    }
    note("zero-g: " + in.zero_g);
  }

  // +-1 g: pair them per axis.
  std::map<std::string, std::pair<MeanEstimate, std::string>> plus, minus;
  auto one_g = [&](const std::vector<std::string>& args, const char* opt,
                   std::map<std::string, std::pair<MeanEstimate, std::string>>& dst) {
    for (const auto& a : args) {
      auto [axis, file] = split_key(a, opt, false);
      if (!axis.empty() && axis != "x" && axis != "y")
        throw InputError("<command line>", 0, opt, "axis must be x or y, got '" + axis + "'");
      const MeanEstimate ex = speccheck::mean_estimate(read_volts(file, "acc_x", tb, true)->v);
      const MeanEstimate ey = speccheck::mean_estimate(read_volts(file, "acc_y", tb, true)->v);
      if (axis.empty()) {
        if (zero.empty())
          throw InputError("<command line>", 0, opt, "give the axis (x=FILE) or --zero-g so the axis can be detected");
        axis = std::fabs(ex.mean - zero["x"].mean) >= std::fabs(ey.mean - zero["y"].mean) ? "x" : "y";
        note(std::string(opt) + " " + file + ": axis " + axis + " detected (largest change from 0 g)");
      }
      dst[axis] = {axis == "x" ? ex : ey, file};
    }
  };
  one_g(in.plus_g, "--plus-g", plus);
  one_g(in.minus_g, "--minus-g", minus);
  for (const char* ax : {"x", "y"}) {
    const bool hp = plus.count(ax) > 0, hm = minus.count(ax) > 0;
    if (!hp && !hm) continue;
    if (hp != hm) throw InputError("<command line>", 0, hp ? "--minus-g" : "--plus-g",
                                   std::string("axis ") + ax + " has only one of +1 g / -1 g: give both");
    if (!zero.count(ax)) throw InputError("<command line>", 0, "--zero-g", "the +-1 g checks need the 0 g recording");
    speccheck::OneGMeasurement o;
    o.device = acc_dev;
    o.axis = ax[0] == 'x' ? "X" : "Y";
    o.minus_g_V = minus[ax].first.mean;
    o.minus_conf_V = minus[ax].first.half_width_95;
    o.zero_g_V = zero[ax].mean;
    o.zero_conf_V = zero[ax].half_width_95;
    o.plus_g_V = plus[ax].first.mean;
    o.plus_conf_V = plus[ax].first.half_width_95;
    o.source = plus[ax].second + " / " + minus[ax].second;
    m.one_g.push_back(o);
  }

  // Gyro null and noise from the still recording.
  const std::string still = !in.still.empty() ? in.still : in.zero_g;
  std::optional<MeanEstimate> null_e;
  if (!still.empty()) {
    if (auto g = read_volts(still, "gyro_z", tb, false)) {
      null_e = speccheck::mean_estimate(g->v);
      m.gyro_null.push_back({gyro_dev, null_e->mean, null_e->half_width_95, g->file});
    }
    struct Ch {
      const char* base;
      const char* axis;
      bool acc;
    };
    for (const Ch ch : {Ch{"acc_x", "X", true}, Ch{"acc_y", "Y", true}, Ch{"gyro_z", "Z", false}}) {
      auto v = read_volts(still, ch.base, tb, false);
      if (!v) continue;
      const auto& prof = ch.acc ? tb.accelerometer : tb.gyroscope;
      const double sens = prof.sensitivity_V_per_si.nominal();
      std::vector<double> si(v->v.size());
      for (std::size_t i = 0; i < si.size(); ++i) si[i] = v->v[i] / sens;
      spectral::WelchOptions wo;
      std::size_t seg = 8;
      while (seg * 2 <= si.size() / 4 && seg < 4096) seg *= 2;
      wo.segment_length = seg;
      if (si.size() < 16) throw InputError(v->file, 0, ch.base, "too few samples for a noise density (need >= 16)");
      const auto psd = spectral::welch_psd(si, v->rate_hz, wo);
      const auto band = in.noise_band.value_or(std::make_pair(0.01 * v->rate_hz, 0.1 * v->rate_hz));
      const double fc = fc_of(prof, ch.acc ? tb.accel_C_F : tb.gyro_C_F);
      spectral::NoiseDensity nd;
      try {
        nd = spectral::noise_density(psd, band.first, band.second, fc, true);
      } catch (const std::invalid_argument& e) {
        throw InputError(v->file, 0, ch.base, std::string(e.what()) + " (band " + fmt(band.first, 3) + ".." +
                                                   fmt(band.second, 3) + " Hz)");
      }
      speccheck::NoiseMeasurement n;
      n.device = ch.acc ? acc_dev : gyro_dev;
      n.axis = ch.axis;
      n.kind = ch.acc ? sensor::SensorKind::accelerometer : sensor::SensorKind::gyroscope;
      n.density_si = nd.density_unfiltered;
      n.conf_si = 1.96 * 0.5 * nd.rel_sigma_psd * nd.density_unfiltered;
      n.f1_hz = nd.f1_hz;
      n.f2_hz = nd.f2_hz;
      if (fc > 0.0) n.note = "RC " + fmt(fc, 2) + " Hz (aliased) divided out, mean |H|^2 " + fmt(nd.mean_filter_gain2, 2);
      if (v->counts) {
        const double q_si = tb.adc.volts_per_count() / sens;
        const double floor = q_si / std::sqrt(6.0 * v->rate_hz) / std::sqrt(nd.mean_filter_gain2);
        const double k = ch.acc ? units::mps2_to_ug(1.0) : units::radps_to_dps(1.0);
        n.note += std::string(n.note.empty() ? "" : "; ") + "ADC quantisation floor " + fmt(floor * k, ch.acc ? 0 : 4) +
                  (ch.acc ? " ug/sqrt(Hz)" : " deg/s/sqrt(Hz)") + " after the same correction";
      }
      n.source = v->file;
      m.noise.push_back(n);
    }
    note("still: " + still);
  }

  for (const auto& a : in.rate_table) {
    auto [rate, file] = split_key(a, "--rate-table", true);
    const double dps = parse_double(rate, "<command line>", 0, "--rate-table");
    if (dps == 0.0) throw InputError("<command line>", 0, "--rate-table", "rate must be non-zero");
    if (!null_e) throw InputError("<command line>", 0, "--still", "the rate-table check needs a still recording (gyro null)");
    const auto g = read_volts(file, "gyro_z", tb, true);
    const MeanEstimate e = speccheck::mean_estimate(g->v);
    speccheck::GyroRateMeasurement r;
    r.device = gyro_dev;
    r.null_V = null_e->mean;
    r.null_conf_V = null_e->half_width_95;
    r.rate_V = e.mean;
    r.rate_conf_V = e.half_width_95;
    r.rate_dps = dps;
    r.source = g->file;
    m.gyro_rate.push_back(r);
    note("rate table " + fmt(dps, 3) + " deg/s: " + file);
  }

  for (const auto& a : in.self_test) {
    auto [pin, files] = split_key(a, "--self-test", true);
    const auto c = files.find(',');
    if (c == std::string::npos) throw InputError("<command line>", 0, "--self-test", "expected PIN=LOWFILE,HIGHFILE");
    const std::string lo = files.substr(0, c), hi = files.substr(c + 1);
    const bool acc = pin == "ST";
    if (!acc && pin != "ST1" && pin != "ST2")
      throw InputError("<command line>", 0, "--self-test", "pin must be ST (accelerometer), ST1 or ST2 (gyro)");
    std::vector<std::pair<std::string, std::string>> chans;
    if (acc) chans = {{"acc_x", "X"}, {"acc_y", "Y"}};
    else chans = {{"gyro_z", "Z"}};
    for (const auto& [base, axis] : chans) {
      const MeanEstimate el = speccheck::mean_estimate(read_volts(lo, base, tb, true)->v);
      const MeanEstimate eh = speccheck::mean_estimate(read_volts(hi, base, tb, true)->v);
      speccheck::SelfTestMeasurement t;
      t.device = acc ? acc_dev : gyro_dev;
      t.axis = axis;
      t.pin = pin;
      t.kind = acc ? sensor::SensorKind::accelerometer : sensor::SensorKind::gyroscope;
      t.low_V = el.mean;
      t.low_conf_V = el.half_width_95;
      t.high_V = eh.mean;
      t.high_conf_V = eh.half_width_95;
      t.source = lo + " / " + hi;
      m.self_test.push_back(t);
    }
    note("self-test " + pin + ": " + files);
  }

  if (!in.temp_sweep.empty()) {
    const auto tv = read_volts(in.temp_sweep, "gyro_temp", tb, true);
    if (!tb.gyroscope.temperature_sensor)
      throw InputError(tb.source_file, 0, "temperature_sensor", "the gyro profile has no temperature sensor scale");
    const auto& ts = *tb.gyroscope.temperature_sensor;
    std::vector<double> T(tv->v.size());
    double tlo = 1e300, thi = -1e300;
    for (std::size_t i = 0; i < T.size(); ++i) {
      T[i] = ts.T_ref_K + (tv->v[i] - ts.V_at_ref) / ts.scale_V_per_K;
      tlo = std::min(tlo, T[i]);
      thi = std::max(thi, T[i]);
    }
    if (thi - tlo < 1.0)
      throw InputError(tv->file, 0, "gyro_temp_counts",
                       "temperature varies by only " + fmt(thi - tlo, 2) + " K: a tempco needs a sweep of >= 1 K");
    struct Ch {
      const char* base;
      const char* axis;
      bool acc;
    };
    for (const Ch ch : {Ch{"acc_x", "X", true}, Ch{"acc_y", "Y", true}, Ch{"gyro_z", "Z", false}}) {
      auto v = read_volts(in.temp_sweep, ch.base, tb, false);
      if (!v) continue;
      const auto fit = speccheck::fit_line(T, v->v);
      speccheck::TempcoMeasurement t;
      t.device = ch.acc ? acc_dev : gyro_dev;
      t.axis = ch.axis;
      t.kind = ch.acc ? sensor::SensorKind::accelerometer : sensor::SensorKind::gyroscope;
      t.slope_V_per_K = fit.slope;
      t.conf_V_per_K = fit.slope_half_width_95;
      t.T_lo_K = tlo;
      t.T_hi_K = thi;
      t.source = v->file;
      m.tempco.push_back(t);
    }
    note("temperature sweep: " + in.temp_sweep);
  }
  return m;
}

}  // namespace memsnav::io
