// The `spec-check` job: measurements (from the YAML or from test-bed recordings, each recording read
// once) evaluated against the datasheet limits.
#include "memsnav/app/spec_check.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "clock.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/channels.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/speccheck_measurements.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/spectral/welch.hpp"

namespace memsnav::app {
namespace {

using speccheck::MeanEstimate;

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// One test-bed channel of a recording in volts (counts preferred, volts accepted).
struct Volts {
  std::vector<double> v;  // V
  detail::Pieces pieces;  // contiguous runs between time gaps, and the rate
  std::string file;
  bool counts = false;
};

enum Slot : std::size_t { kAccX, kAccY, kGyroZ, kGyroTemp, kSlots };
constexpr const char* kBase[kSlots] = {"acc_x", "acc_y", "gyro_z", "gyro_temp"};

// Every recording named in the request, each read once with all the test-bed channels it has.
class Recordings {
 public:
  Recordings(const sensor::TestBedConfig& tb, std::optional<TimeAxisOptions::Duplicates> time_policy)
      : tb_(tb), time_policy_(time_policy) {}

  /// The channel `slot` of `file`; nullopt when absent and not required.
  const Volts* get(const std::filesystem::path& file, Slot slot, bool required) {
    auto it = cache_.find(file.string());
    if (it == cache_.end()) it = cache_.emplace(file.string(), read(file, clips_)).first;
    const auto& v = it->second[slot];
    if (!v && required)
      throw InputError(file.string(), 0, std::string(kBase[slot]) + "_counts",
                       std::string("channel missing (need ") + kBase[slot] + "_counts or " + kBase[slot] + "_V)");
    return v ? &*v : nullptr;
  }
  /// Every recording read so far, in the order read, with its clipped samples.
  const std::vector<RecordingClips>& clips() const { return clips_; }

 private:
  // One open_source per file: the layout says which channels it has, one stream reads them all; the
  // clipped samples of the channels read are appended to `clips`.
  std::vector<std::optional<Volts>> read(const std::filesystem::path& file, std::vector<RecordingClips>& clips) const {
    io::SourceOptions so;
    so.adc_bits = tb_.adc.bits;
    so.table_adc_bits = tb_.adc.bits;  // the test bed's ADC recorded these tables too
    // Without a time column: the file's '# rate_hz:' line, else the test bed's nominal interval.
    const double nominal_hz = 1.0 / tb_.sample_interval_s;
    so.table_rate_hz = nominal_hz;
    so.time_policy = time_policy_;
    // "csv:" names the format (test-bed recordings are CSV tables): no sniffing of the file first.
    std::unique_ptr<Source> src = io::open_source(file.string(), so);  // a path or any source spec
    const Layout& lay = src->layout();
    io::ChannelSelection sel;
    std::vector<std::size_t> slot_of;
    std::vector<bool> is_counts;
    for (std::size_t k = 0; k < kSlots; ++k) {
      for (const char* suf : {"_counts", "_V"}) {
        const std::string name = std::string(kBase[k]) + suf;
        if (!lay.find(name)) continue;
        sel.channels.push_back(name);
        slot_of.push_back(k);
        is_counts.push_back(std::string(suf) == "_counts");
        break;
      }
    }
    std::vector<std::optional<Volts>> out(kSlots);
    if (sel.channels.empty()) {
      clips.push_back({src->position().file, ClipCounter(sel.channels).summary()});
      return out;
    }
    const bool from_time_column = src->info().time_source.rfind("column", 0) == 0;
    const double meta_hz = src->info().rate_hz;
    io::ChannelStream stream(std::move(src), sel);
    io::ChannelColumns all, block;
    all.values.resize(sel.channels.size());
    ClipCounter clipped(sel.channels);
    while (stream.next_block(block)) {
      const std::size_t base = all.rows();
      for (std::size_t i = 0; i < block.rows(); ++i)
        clipped.add_mask(i < block.saturated.size() ? block.saturated[i] : 0U, block.t_ns[i], base + i);
      all.t_ns.insert(all.t_ns.end(), block.t_ns.begin(), block.t_ns.end());
      all.line.insert(all.line.end(), block.line.begin(), block.line.end());
      for (std::size_t c = 0; c < sel.channels.size(); ++c)
        all.values[c].insert(all.values[c].end(), block.values[c].begin(), block.values[c].end());
      for (std::size_t g : block.gap_before) all.gap_before.push_back(base + g);
    }
    const std::string fname = stream.source().position().file;
    clips.push_back({fname, clipped.summary()});
    if (all.rows() < 2) throw InputError(fname, 0, sel.channels.front(), "fewer than 2 samples");
    // Pieces between gaps, and the rate: mean interval within the pieces (or the nominal rate).
    detail::Pieces pieces;
    std::size_t begin = 0;
    for (std::size_t g : all.gap_before) {
      pieces.ranges.push_back({begin, g});
      pieces.gaps.push_back({1e-9 * static_cast<double>(all.t_ns[g]),
                             1e-9 * static_cast<double>(all.t_ns[g] - all.t_ns[g - 1]), all.line[g]});
      begin = g;
    }
    pieces.ranges.push_back({begin, all.rows()});
    if (from_time_column) {
      std::int64_t span = 0;
      std::size_t intervals = 0;
      for (const auto& [b, e] : pieces.ranges)
        if (e - b > 1) { span += all.t_ns[e - 1] - all.t_ns[b]; intervals += e - b - 1; }
      if (intervals == 0 || span <= 0) throw InputError(fname, 0, "t_s", "no two consecutive samples without a gap");
      pieces.rate_hz = static_cast<double>(intervals) / (1e-9 * static_cast<double>(span));
    } else {
      pieces.rate_hz = meta_hz > 0.0 ? meta_hz : nominal_hz;
    }
    for (std::size_t c = 0; c < sel.channels.size(); ++c) {
      Volts v;
      v.file = fname;
      v.counts = is_counts[c];
      v.pieces = pieces;
      const double scale = v.counts ? tb_.adc.volts_per_count() : 1.0;
      // Values are finite and plausible for their unit: the csv source checked them (unit_info max_abs).
      v.v.reserve(all.rows());
      for (std::size_t i = 0; i < all.rows(); ++i) v.v.push_back(all.values[c][i] * scale);
      out[slot_of[c]] = std::move(v);
    }
    return out;
  }
  const sensor::TestBedConfig& tb_;
  std::optional<TimeAxisOptions::Duplicates> time_policy_;
  std::map<std::string, std::vector<std::optional<Volts>>> cache_;
  std::vector<RecordingClips> clips_;
};

double fc_of(const sensor::AnalogSensorProfile& p, double C_F) {
  const double R = p.filter_R_ohm.nominal();
  if (std::isnan(R) || std::isnan(C_F) || !(C_F > 0.0)) return 0.0;
  return 1.0 / (2.0 * units::kPi * R * C_F);
}

struct Ch {
  Slot slot;
  const char* axis;
  bool acc;
};
constexpr Ch kNoiseChannels[] = {{kAccX, "X", true}, {kAccY, "Y", true}, {kGyroZ, "Z", false}};

speccheck::NoiseMeasurement noise_of(const Volts& v, const Ch& ch, const sensor::TestBedConfig& tb,
                                     const SpecCheckRequest& in) {
  const auto& prof = ch.acc ? tb.accelerometer : tb.gyroscope;
  const double sens = prof.sensitivity_V_per_si.nominal();
  std::vector<double> si(v.v.size());
  for (std::size_t i = 0; i < si.size(); ++i) si[i] = v.v[i] / sens;
  std::size_t longest = 0;
  for (const auto& [b, e] : v.pieces.ranges) longest = std::max(longest, e - b);
  const double rate = v.pieces.rate_hz;
  spectral::WelchOptions wo;
  std::size_t seg = 8;
  while (seg * 2 <= longest / 4 && seg < 4096) seg *= 2;
  wo.segment_length = seg;
  if (longest < 16) throw InputError(v.file, 0, kBase[ch.slot], "too few samples for a noise density (need >= 16)");
  std::size_t used = 0;
  std::vector<std::string> notes;
  const auto psd = detail::pooled_welch(si, v.pieces, rate, wo, used, notes);
  const auto band = in.noise_band_hz.value_or(std::make_pair(0.01 * rate, 0.1 * rate));
  const double fc = fc_of(prof, ch.acc ? tb.accel_C_F : tb.gyro_C_F);
  spectral::NoiseDensity nd;
  try {
    nd = spectral::noise_density(psd, band.first, band.second, fc, true);
  } catch (const std::invalid_argument& e) {
    throw InputError(v.file, 0, kBase[ch.slot],
                     std::string(e.what()) + " (band " + fmt(band.first, 3) + ".." + fmt(band.second, 3) + " Hz)");
  }
  speccheck::NoiseMeasurement n;
  n.device = ch.acc ? "accelerometer" : "gyroscope";
  n.axis = ch.axis;
  n.kind = ch.acc ? sensor::SensorKind::accelerometer : sensor::SensorKind::gyroscope;
  n.density_si = nd.density_unfiltered;
  n.conf_si = 1.96 * 0.5 * nd.rel_sigma_psd * nd.density_unfiltered;
  n.f1_hz = nd.f1_hz;
  n.f2_hz = nd.f2_hz;
  if (fc > 0.0) n.note = "RC " + fmt(fc, 2) + " Hz (aliased) divided out, mean |H|^2 " + fmt(nd.mean_filter_gain2, 2);
  if (v.counts) {
    const double q_si = tb.adc.volts_per_count() / sens;
    const double floor = q_si / std::sqrt(6.0 * rate) / std::sqrt(nd.mean_filter_gain2);
    const double k = ch.acc ? units::mps2_to_ug(1.0) : units::radps_to_dps(1.0);
    n.note += std::string(n.note.empty() ? "" : "; ") + "ADC quantisation floor " + fmt(floor * k, ch.acc ? 0 : 4) +
              (ch.acc ? " ug/sqrt(Hz)" : " deg/s/sqrt(Hz)") + " after the same correction";
  }
  if (!v.pieces.gaps.empty())
    n.note += std::string(n.note.empty() ? "" : "; ") + std::to_string(v.pieces.gaps.size()) +
              " time gap(s): segments within the pieces";
  n.source = v.file;
  return n;
}

void check_request(const SpecCheckRequest& q) {
  if (q.noise_band_hz && !(q.noise_band_hz->first >= 0.0 && q.noise_band_hz->second > q.noise_band_hz->first &&
                           std::isfinite(q.noise_band_hz->second)))
    throw RequestError("noise_band_hz", "band needs 0 <= F1 < F2 (Hz)");
  if (q.supply_V && (!(*q.supply_V > 0.0) || !std::isfinite(*q.supply_V)))
    throw RequestError("supply_V", "must be a positive number of volts");
  for (std::size_t i = 0; i < q.rate_table.size(); ++i)
    if (q.rate_table[i].rate_dps == 0.0 || !std::isfinite(q.rate_table[i].rate_dps))
      throw RequestError("rate_table[" + std::to_string(i) + "]", "rate must be non-zero");
  for (std::size_t i = 0; i < q.self_test.size(); ++i) {
    const auto& p = q.self_test[i].pin;
    if (p != "ST" && p != "ST1" && p != "ST2")
      throw RequestError("self_test[" + std::to_string(i) + "]", "pin must be ST (accelerometer), ST1 or ST2 (gyro)");
  }
}

// Tempcos of every channel of the temperature sweep against the gyro's TEMP channel.
void add_tempcos(Recordings& rec, const std::filesystem::path& sweep, const sensor::TestBedConfig& tb,
                 speccheck::SpecMeasurements& m) {
  const std::string acc_dev = "accelerometer", gyro_dev = "gyroscope";
  const Volts* tv = rec.get(sweep, kGyroTemp, true);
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
  for (const Ch& ch : kNoiseChannels) {
    const Volts* v = rec.get(sweep, ch.slot, false);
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
  }

}  // namespace

speccheck::SpecMeasurements measure_from_recordings(const sensor::TestBedConfig& tb, const SpecCheckRequest& in,
                                                    std::vector<RecordingClips>* recordings) {
  check_request(in);
  speccheck::SpecMeasurements m;
  m.supply_V = in.supply_V.value_or(tb.supply_V);
  m.title = "recordings, test bed " + tb.name;
  const std::string acc_dev = "accelerometer", gyro_dev = "gyroscope";
  const auto note = [&](const std::string& s) {
    if (in.progress) in.progress(s, 0, 0);
  };
  Recordings rec(tb, in.time_policy);

  std::map<std::string, MeanEstimate> zero;  // axis -> 0 g mean
  if (!in.zero_g.empty()) {
    for (const Slot sl : {kAccX, kAccY}) {
      const Volts* v = rec.get(in.zero_g, sl, true);
      const MeanEstimate e = speccheck::mean_estimate(v->v);
      const std::string ax = sl == kAccX ? "x" : "y";
      zero[ax] = e;
      speccheck::ZeroGMeasurement z;
      z.device = acc_dev;
      z.axis = sl == kAccX ? "X" : "Y";
      z.mean_V = e.mean;
      z.conf_V = e.half_width_95;
      z.min_V = e.min;
      z.max_V = e.max;
      z.samples = e.n;
      z.source = v->file;
      m.zero_g.push_back(z);
    }
    note("zero-g: " + in.zero_g.string());
  }

  // +-1 g: pair them per axis.
  std::map<std::string, std::pair<MeanEstimate, std::string>> plus, minus;
  const auto one_g = [&](const std::vector<OneGFile>& files, const char* field,
                         std::map<std::string, std::pair<MeanEstimate, std::string>>& dst) {
    for (std::size_t i = 0; i < files.size(); ++i) {
      const auto& f = files[i];
      const MeanEstimate ex = speccheck::mean_estimate(rec.get(f.file, kAccX, true)->v);
      const MeanEstimate ey = speccheck::mean_estimate(rec.get(f.file, kAccY, true)->v);
      std::string axis = f.axis == OneGFile::Axis::x ? "x" : f.axis == OneGFile::Axis::y ? "y" : "";
      if (axis.empty()) {
        if (zero.empty())
          throw RequestError(std::string(field) + "[" + std::to_string(i) + "]",
                             "give the axis (x=FILE) or the 0 g recording so the axis can be detected");
        axis = std::fabs(ex.mean - zero["x"].mean) >= std::fabs(ey.mean - zero["y"].mean) ? "x" : "y";
        note(std::string(field == std::string("plus_g") ? "+1 g " : "-1 g ") + f.file.string() + ": axis " + axis +
             " detected (largest change from 0 g)");
      }
      dst[axis] = {axis == "x" ? ex : ey, f.file.string()};
    }
  };
  one_g(in.plus_g, "plus_g", plus);
  one_g(in.minus_g, "minus_g", minus);
  for (const char* ax : {"x", "y"}) {
    const bool hp = plus.count(ax) > 0, hm = minus.count(ax) > 0;
    if (!hp && !hm) continue;
    if (hp != hm)
      throw RequestError(hp ? "minus_g" : "plus_g", std::string("axis ") + ax + " has only one of +1 g / -1 g: give both");
    if (!zero.count(ax)) throw RequestError("zero_g", "the +-1 g checks need the 0 g recording");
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
  const std::filesystem::path still = !in.still.empty() ? in.still : in.zero_g;
  std::optional<MeanEstimate> null_e;
  if (!still.empty()) {
    if (const Volts* g = rec.get(still, kGyroZ, false)) {
      null_e = speccheck::mean_estimate(g->v);
      m.gyro_null.push_back({gyro_dev, null_e->mean, null_e->half_width_95, g->file});
    }
    for (const Ch& ch : kNoiseChannels)
      if (const Volts* v = rec.get(still, ch.slot, false)) m.noise.push_back(noise_of(*v, ch, tb, in));
    note("still: " + still.string());
  }

  for (std::size_t i = 0; i < in.rate_table.size(); ++i) {
    const auto& rt = in.rate_table[i];
    if (!null_e) throw RequestError("still", "the rate-table check needs a still recording (gyro null)");
    const Volts* g = rec.get(rt.file, kGyroZ, true);
    const MeanEstimate e = speccheck::mean_estimate(g->v);
    speccheck::GyroRateMeasurement r;
    r.device = gyro_dev;
    r.null_V = null_e->mean;
    r.null_conf_V = null_e->half_width_95;
    r.rate_V = e.mean;
    r.rate_conf_V = e.half_width_95;
    r.rate_dps = rt.rate_dps;
    r.source = g->file;
    m.gyro_rate.push_back(r);
    note("rate table " + fmt(rt.rate_dps, 3) + " deg/s: " + rt.file.string());
  }

  for (const auto& st : in.self_test) {
    const bool acc = st.pin == "ST";
    std::vector<std::pair<Slot, std::string>> chans;
    if (acc) chans = {{kAccX, "X"}, {kAccY, "Y"}};
    else chans = {{kGyroZ, "Z"}};
    for (const auto& [slot, axis] : chans) {
      const MeanEstimate el = speccheck::mean_estimate(rec.get(st.low, slot, true)->v);
      const MeanEstimate eh = speccheck::mean_estimate(rec.get(st.high, slot, true)->v);
      speccheck::SelfTestMeasurement t;
      t.device = acc ? acc_dev : gyro_dev;
      t.axis = axis;
      t.pin = st.pin;
      t.kind = acc ? sensor::SensorKind::accelerometer : sensor::SensorKind::gyroscope;
      t.low_V = el.mean;
      t.low_conf_V = el.half_width_95;
      t.high_V = eh.mean;
      t.high_conf_V = eh.half_width_95;
      t.source = st.low.string() + " / " + st.high.string();
      m.self_test.push_back(t);
    }
    note("self-test " + st.pin + ": " + st.low.string() + "," + st.high.string());
  }

  if (!in.temp_sweep.empty()) {
    add_tempcos(rec, in.temp_sweep, tb, m);
    note("temperature sweep: " + in.temp_sweep.string());
  }
  if (recordings) *recordings = rec.clips();
  return m;
}

SpecCheckResult spec_check(const SpecCheckRequest& q) {
  std::optional<sensor::AnalogSensorProfile> accel, gyro;
  const auto take_profile = [&](const std::string& name) {
    const std::string type = io::profile_type(name);
    if (type == "accelerometer") accel = io::load_profile(name);
    else if (type == "gyroscope") gyro = io::load_profile(name);
    else if (type == "testbed") {
      const auto tb = io::load_testbed(name);
      accel = tb.accelerometer;
      gyro = tb.gyroscope;
    } else {
      throw InputError(name, 0, "type", "not a sensor profile or test bed: '" + type + "'");
    }
  };
  SpecCheckResult r;
  if (!q.measurements.empty()) {
    if (!q.testbed.empty()) throw RequestError("testbed", "use either the measurements file or a test bed");
    const auto f = io::load_spec_measurements(q.measurements);
    r.measurements = f.measurements;
    // Profiles named in the file first; the request's override.
    if (!f.accelerometer_profile.empty()) accel = io::load_profile(f.accelerometer_profile);
    if (!f.gyroscope_profile.empty()) gyro = io::load_profile(f.gyroscope_profile);
    for (const auto& p : q.profiles) take_profile(p);
    r.source = q.measurements.filename().string();
  } else {
    if (q.testbed.empty())
      throw RequestError("measurements", "give a measurements file, or a test bed with recordings");
    const auto tb = io::load_testbed(q.testbed);
    accel = tb.accelerometer;
    gyro = tb.gyroscope;
    for (const auto& p : q.profiles) take_profile(p);
    r.measurements = measure_from_recordings(tb, q, &r.recordings);
    r.source = "recordings";
  }
  try {
    r.lines = speccheck::evaluate(r.measurements, accel ? &*accel : nullptr, gyro ? &*gyro : nullptr);
  } catch (const std::invalid_argument& e) {
    throw InputError(q.measurements.empty() ? "<recordings>" : q.measurements.string(), 0, "", e.what());
  }
  if (r.lines.empty()) throw InputError(q.measurements.empty() ? "<recordings>" : q.measurements.string(), 0, "",
                                        "no measurement to check");
  r.summary = speccheck::summarize(r.lines);
  return r;
}

}  // namespace memsnav::app
