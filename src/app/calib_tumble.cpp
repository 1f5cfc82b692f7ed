#include "memsnav/app/calib_tumble.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sensor/analog.hpp"

namespace fs = std::filesystem;

namespace memsnav::app {
namespace {

const char* kAxis[3] = {"x", "y", "z"};

TumbleReadingsResult from_readings(const TumbleRequest& q) {
  if (q.plus.size() != q.minus.size() || q.plus.empty() || q.plus.size() > 3)
    throw RequestError(q.plus.empty() ? "plus" : "minus", "need 1-3 axes with one +1 g and one -1 g reading each");
  if (!q.zero.empty() && q.zero.size() != q.plus.size())
    throw RequestError("zero", "give one 0 g reading per axis or none");
  TumbleReadingsResult r;
  r.unit = q.unit.empty() ? "V" : q.unit;
  for (std::size_t i = 0; i < q.plus.size(); ++i)
    r.axis.push_back(calib::tumble_axis(q.plus[i], q.minus[i], q.zero.empty() ? std::nan("") : q.zero[i], "readings"));
  return r;
}

TumbleFilesResult from_files(const TumbleRequest& q) {
  if (q.plus_file.empty() || q.minus_file.empty())
    throw RequestError(q.plus_file.empty() ? "plus_file" : "minus_file", "give both the +1 g and the -1 g recording");
  if (q.points < 0) throw RequestError("points", "must be >= 1 (0 = all)");
  const auto tb = io::load_testbed(q.testbed);
  const ChannelRecording rp = read_channel_recording(q.plus_file, tb, q.channel);
  const ChannelRecording rm = read_channel_recording(q.minus_file, tb, q.channel);
  const auto p = channel_mean(rp, q.channel, q.points, tb.adc);
  const auto m = channel_mean(rm, q.channel, q.points, tb.adc);
  TumbleFilesResult r;
  r.channel = q.channel;
  r.v_plus_g_V = p.mean_V;
  r.v_minus_g_V = m.mean_V;
  r.axis = calib::tumble_axis(p.mean_V, m.mean_V, std::nan(""), q.plus_file);
  // Ratiometric part with a measured supply: refer SF and B to the profile's nominal supply so they
  // compare with the data sheet and apply at any later supply (analog.hpp correct_for_supply).
  const double vs = 0.5 * (mean_supply_V(rp, q.points) + mean_supply_V(rm, q.points));
  const double g0 = units::kStandardGravity;
  r.supply_measured_V = vs;
  r.supply_reference_V = tb.accelerometer.supply_nominal_V;
  if (!std::isnan(vs)) {
    const sensor::Transfer at_vs{r.axis.bias, r.axis.scale_per_g / g0};
    const auto nom = sensor::correct_for_supply(tb.accelerometer, at_vs, vs, tb.accelerometer.supply_nominal_V);
    r.axis.bias = nom.zero_V;
    r.axis.scale_per_g = nom.sensitivity_V_per_si * g0;
  }
  const auto& s = tb.accelerometer.sensitivity_V_per_si;
  r.sf_within_datasheet = s.within(std::fabs(r.axis.scale_per_g) / g0);  // a reversed mounting gives a negative SF
  r.bias_within_datasheet = tb.accelerometer.zero_V.within(r.axis.bias);
  r.sf_min_V_per_g = s.min * g0;
  r.sf_max_V_per_g = s.max * g0;
  r.bias_min_V = tb.accelerometer.zero_V.min;
  r.bias_max_V = tb.accelerometer.zero_V.max;
  if (q.store.empty()) return r;
  if (q.serial.empty()) throw RequestError("serial", "required when storing the result");
  const std::string ax = axis_of(q.channel);
  io::CalibrationRecord cr;
  cr.profile = tb.name;
  cr.method = "tumble-1g";
  cr.sensor_serial = q.serial;
  cr.sources = {io::describe_source(q.plus_file, "plus_1g"), io::describe_source(q.minus_file, "minus_1g")};
  cr.parameters = {{ax + "_sf_V_per_g", r.axis.scale_per_g}, {ax + "_bias_V", r.axis.bias},
                   {ax + "_v_plus_g_V", p.mean_V}, {ax + "_v_minus_g_V", m.mean_V}};
  if (!std::isnan(vs)) {
    cr.parameters.emplace_back("supply_measured_V", vs);
    cr.parameters.emplace_back("supply_reference_V", tb.accelerometer.supply_nominal_V);
    cr.notes.push_back("SF and bias referred to the nominal supply from the measured supply_V channel");
  }
  r.calibration_id = io::CalibrationStore(q.store).save(cr);
  return r;
}

// Without acc_cols: the file's acc_x_*, acc_y_*, acc_z_* channels, the first `axes` of them (what
// `calib simulate tumble` and the recorder write), so a recording memsnav made needs no column option.
std::vector<std::string> default_acc_columns(const std::string& file, int axes) {
  io::SourceOptions o;
  o.adc_bits = 0;
  o.check_profile = false;
  o.table_rate_hz = 1.0;
  const Layout layout = io::open_source("csv:" + file, o)->layout();
  std::vector<std::string> cols;
  for (const char* axis : {"acc_x_", "acc_y_", "acc_z_"}) {
    for (const auto& c : layout.channels)
      if (c.name.rfind(axis, 0) == 0) {
        cols.push_back(c.name);
        break;
      }
  }
  if (static_cast<int>(cols.size()) > axes) cols.resize(static_cast<std::size_t>(axes));
  return cols;
}

calib::TumbleRecording read_recording(const TumbleRequest& q, const std::string& file, int axes) {
  calib::TumbleRecording tr;
  tr.name = file;
  const std::string f = resolve_imu_format(q.format, file);
  if (f == "imu_tk" || f == "mpu6050") {
    const io::ImuRecording rec = f == "imu_tk" ? io::read_imu_tk(file, "") : io::read_mpu6050(file);
    tr.t_s = rec.t_s;
    tr.acc = rec.acc;
    return tr;
  }
  if (f != "csv") throw RequestError("format", "unknown format '" + f + "' (mpu6050, csv, imu_tk)");
  const std::vector<std::string> cols = q.acc_cols.empty() ? default_acc_columns(file, axes) : q.acc_cols;
  if (cols.empty() || cols.size() > 3 || static_cast<int>(cols.size()) != axes)
    throw RequestError("acc_cols", "give 1-3 accelerometer columns (x[,y[,z]]) matching axes");
  const io::ChannelData d = read_table_channels(file, cols, q.t_col);
  const std::size_t n = d.data.rows();
  tr.t_s.resize(n);
  tr.acc.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    tr.t_s[i] = ns_to_seconds(d.data.t_ns[i]);
    for (std::size_t k = 0; k < cols.size(); ++k) tr.acc[i](static_cast<Eigen::Index>(k)) = d.data.values[k][i];
  }
  if (tr.t_s.size() < 3) throw InputError(file, 0, "", "fewer than 3 samples");
  return tr;
}

calib::TumbleOptions tumble_options(const TumbleRequest& q, int axes) {
  calib::TumbleOptions o;
  o.axes = axes;
  o.detect.threshold_multiplier = q.threshold_multiplier;
  o.detect.window_s = q.window_s;
  o.detect.min_duration_s = q.min_static_s;
  o.detect.trim_s = q.trim_s;
  o.detect.init_interval_s = q.init_interval_s;
  o.detect.quiet_percentile = q.quiet_percentile;
  using Ref = calib::StaticDetectOptions::Reference;
  if (q.reference == "quietest") o.detect.reference = Ref::quietest;
  else if (q.reference == "initial") o.detect.reference = Ref::initial_interval;
  else throw RequestError("reference", "quietest | initial");
  using Dup = calib::TumbleOptions::Duplicates;
  if (q.duplicates == "error") o.duplicates = Dup::error;
  else if (q.duplicates == "merge") o.duplicates = Dup::merge;
  else if (q.duplicates == "longest") o.duplicates = Dup::longest;
  else if (q.duplicates == "aligned") o.duplicates = Dup::aligned;
  else throw RequestError("duplicates", "error | merge | longest | aligned");
  o.max_tilt_deg = q.max_tilt_deg;
  o.partial = q.partial;
  if (!q.nominal_bias.empty()) o.nominal_bias = per_axis(q.nominal_bias, "nominal_bias");
  if (!q.nominal_scale_per_g.empty()) o.nominal_scale_per_g = per_axis(q.nominal_scale_per_g, "nominal_scale_per_g");
  return o;
}

// Static intervals over the recordings (one panel per recording, at most 6): the measured axes.
std::string plot_intervals(const std::string& dir, const std::vector<calib::TumbleRecording>& recs,
                           const calib::TumbleResult& R, int axes, const std::string& unit) {
  fs::create_directories(dir);
  const auto na = static_cast<Eigen::Index>(axes);
  std::vector<io::PlotSpec> panels;
  for (std::size_t r = 0; r < recs.size() && r < 6; ++r) {
    io::PlotSpec p{io::plot_text(fs::path(recs[r].name).parent_path().filename().string() + "/" +
                                 fs::path(recs[r].name).filename().string()),
                   "black: static interval used for its pose, grey: static but not used", "time (s)",
                   "output (" + unit + ")", false, false, false, "outside right top", {}};
    const std::size_t step = std::max<std::size_t>(1, recs[r].t_s.size() / 3000);
    for (Eigen::Index k = 0; k < na; ++k) {
      io::PlotSeries s{std::string("acc ") + kAxis[k], {}, {}, "lines", {}, {}, ""};
      for (std::size_t i = 0; i < recs[r].t_s.size(); i += step) {
        s.x.push_back(recs[r].t_s[i]);
        s.y.push_back(recs[r].acc[i](k));
      }
      p.series.push_back(s);
    }
    bool said_used = false, said_unused = false;
    for (const auto& iv : R.intervals) {
      if (iv.source != recs[r].name) continue;
      for (Eigen::Index k = 0; k < na; ++k) {
        io::PlotSeries s{"", {iv.t_begin_s, iv.t_end_s}, {iv.mean(k), iv.mean(k)}, "lines", {}, {},
                         iv.used ? "lw 5 lc rgb '#000000'" : "lw 4 lc rgb '#aaaaaa'"};
        bool& said = iv.used ? said_used : said_unused;
        if (!said) s.title = iv.used ? "used (pose mean)" : "static, not used";
        said = true;
        p.series.push_back(s);
      }
    }
    panels.push_back(p);
  }
  const auto fp = fs::path(dir) / "tumble_intervals.png";
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = static_cast<int>((panels.size() + 1) / static_cast<std::size_t>(cols));
  io::write_plot_grid(fp, panels, rows, cols, 1200, 350 * rows + 100);
  return fp.string();
}

TumbleRecordingsResult from_recordings(const TumbleRequest& q) {
  if (q.positions.empty() && q.recordings.empty()) throw RequestError("recordings", "give at least one recording");
  const std::string f0 = q.positions.empty() ? q.recordings.front() : q.positions.front().substr(0, q.positions.front().rfind('='));
  int axes = q.axes;
  if (axes == 0 && !q.acc_cols.empty()) axes = static_cast<int>(q.acc_cols.size());
  // A CSV without --acc-cols: as many axes as its accelerometer channels (a 1-axis recording is 1-axis).
  if (axes == 0 && resolve_imu_format(q.format, f0) == "csv") axes = static_cast<int>(default_acc_columns(f0, 3).size());
  if (axes == 0) axes = 3;
  if (axes < 1 || axes > 3) throw RequestError("axes", "must be 1, 2 or 3");
  std::vector<calib::TumbleRecording> recs;
  for (const auto& p : q.positions) {
    const auto eq = p.rfind('=');
    if (eq == std::string::npos) throw RequestError("positions", "expected FILE=+z style, got '" + p + "'");
    calib::TumbleRecording r = read_recording(q, p.substr(0, eq), axes);
    r.pose = p.substr(eq + 1);
    recs.push_back(std::move(r));
  }
  for (const auto& f : q.recordings) recs.push_back(read_recording(q, f, axes));
  std::string unit = q.unit;
  if (unit.empty()) {
    unit = fs::path(f0).extension() == ".mat" ? "counts" : resolve_imu_format(q.format, f0) == "mpu6050" ? "g" : "units";
    // A CSV channel carries its unit in its name (acc_x_V, acc_x_counts).
    if (unit == "units") {
      const auto cols = q.acc_cols.empty() ? default_acc_columns(f0, axes) : q.acc_cols;
      const auto u = cols.empty() ? std::nullopt : unit_from_channel_name(cols.front());
      if (u && *u != Unit::unitless) unit = std::string(unit_suffix(*u));
    }
  }
  calib::TumbleOptions o = tumble_options(q, axes);
  if (unit == "g") {  // readings already in g (MPU6050): the priors are known
    if (!o.nominal_bias) o.nominal_bias = Eigen::Vector3d::Zero();
    if (!o.nominal_scale_per_g) o.nominal_scale_per_g = Eigen::Vector3d::Ones();
  }
  if (q.progress) q.progress(fmt::format("calib tumble: {} recording(s), {}-axis", recs.size(), axes), 0, recs.size());
  TumbleRecordingsResult r;
  r.fit = calib::tumble_from_recordings(recs, o);
  r.unit = unit;
  r.axes = axes;
  r.g = q.g;
  for (const auto& c : r.fit.checks) r.max_tilt_deg = std::max(r.max_tilt_deg, c.tilt_deg);
  if (!q.plot_dir.empty()) r.figures.push_back(plot_intervals(q.plot_dir, recs, r.fit, axes, unit));
  return r;
}

}  // namespace

TumbleJobResult calib_tumble(const TumbleRequest& q) {
  const bool readings = !q.plus.empty() || !q.minus.empty();
  const bool files = !q.plus_file.empty() || !q.minus_file.empty();
  const bool recordings = !q.positions.empty() || !q.recordings.empty();
  if (!readings && !files && !recordings)
    throw RequestError("", "nothing to calibrate: give +-1 g readings, one recording per pose, or recordings with static intervals");
  if (files && (readings || recordings))
    throw RequestError("plus_file", "one recording per pose cannot be combined with readings or recordings with static intervals");
  TumbleJobResult out;
  if (readings) out.readings = from_readings(q);
  if (files) out.files = from_files(q);
  if (recordings) out.recordings = from_recordings(q);
  return out;
}

}  // namespace memsnav::app
