#include "memsnav/app/calib_multi_position.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/calibration_file.hpp"

namespace fs = std::filesystem;

namespace memsnav::app {
namespace {

calib::MultiPositionOptions fit_options(const MultiPositionRequest& q, const std::string& fmt_name, const std::string& name) {
  calib::MultiPositionOptions o;
  o.gravity_mps2 = q.g;
  o.detect.init_interval_s = q.init_interval_s;
  o.detect.threshold_multiplier = q.threshold_multiplier;
  o.detect.window_s = q.window_s;
  o.detect.min_duration_s = q.min_static_s;
  o.detect.trim_s = q.trim_s;
  o.detect.source_name = name;
  o.min_poses = q.min_poses;
  if (!q.acc_init_bias.empty()) {
    o.acc_init_bias_set = true;
    o.acc_init_bias = per_axis(q.acc_init_bias, "acc_init_bias");
  } else if (fmt_name == "imu_tk") {
    o.acc_init_bias_set = true;  // the publisher's example: 16-bit offset binary
    o.acc_init_bias = Eigen::Vector3d::Constant(32768.0);
  }
  if (!q.acc_init_scale.empty()) {
    o.acc_init_scale_set = true;
    o.acc_init_scale = per_axis(q.acc_init_scale, "acc_init_scale");
  }
  if (!q.gyro_init_scale.empty())
    o.gyro_init_scale = per_axis(q.gyro_init_scale, "gyro_init_scale");
  else if (fmt_name == "imu_tk")
    o.gyro_init_scale = Eigen::Vector3d::Constant(1.0 / 6258.0);
  else if (fmt_name == "mpu6050")  // dps, X sign flipped (SOURCE.txt)
    o.gyro_init_scale = mpu6050_gyro_scale();
  return o;
}

// Several recordings: static poses detected per file (each with its own initial interval and
// threshold), pooled for the accelerometer fit; no gyro fit (rotations between files are unknown).
void pool_more(const MultiPositionRequest& q, bool uniform, io::ImuRecording& rec, calib::MultiPositionOptions& o,
               calib::MultiPositionResult& r) {
  o.fit_gyro = false;
  r.detection = calib::detect_static_intervals(rec.t_s, rec.acc, o.detect);
  for (const auto& extra : q.more) {
    ImuInput in = q.input;
    in.file = extra;
    in.gyro_file.clear();
    io::ImuRecording e = read_imu(in);
    if (uniform) io::make_uniform_time(e);
    calib::StaticDetectOptions d = o.detect;
    d.source_name = e.name;
    const calib::StaticDetection de = calib::detect_static_intervals(e.t_s, e.acc, d);
    const std::size_t off = rec.t_s.size();
    const double toff = rec.t_s.back() + 1.0 - e.t_s.front();
    for (std::size_t i = 0; i < e.t_s.size(); ++i) {
      rec.t_s.push_back(e.t_s[i] + toff);
      rec.acc.push_back(e.acc[i]);
    }
    for (auto iv : de.intervals) r.detection.intervals.push_back({iv.begin + off, iv.end + off});
    r.detection.variance_measure.insert(r.detection.variance_measure.end(), de.variance_measure.begin(),
                                        de.variance_measure.end());
    if (q.progress) q.progress(fmt::format("  + {} static poses from {}", de.intervals.size(), e.name), 0, 0);
  }
  r.acc = calib::fit_accelerometer(rec.t_s, rec.acc, r.detection.intervals, o);
}

// Cross-check against an imu_tk .calib file.
nlohmann::json compare(const std::string& path, const calib::TriadModel& mine, const calib::MultiPositionResult& r,
                       bool accelerometer, double g) {
  const calib::TriadModel t = io::read_imu_tk_calib(path);
  nlohmann::json c = {{"file", path}, {"model", io::to_json(t)},
                      {"max_abs_T_difference", (t.T - mine.T).cwiseAbs().maxCoeff()},
                      {"max_rel_K_difference", (mine.K.cwiseQuotient(t.K) - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff()},
                      {"max_abs_b_difference_counts", (t.b - mine.b).cwiseAbs().maxCoeff()}};
  if (accelerometer) {
    std::vector<Eigen::Vector3d> v;
    for (const auto& p : r.acc.poses) v.push_back(t.apply(p.raw_mean));
    const auto st = calib::norm_stats(v, g);
    c["gravity_norm_residual_on_our_poses"] = {{"mean_abs_mps2", st.mean_abs}, {"rms_mps2", st.rms}, {"max_abs_mps2", st.max_abs}};
  }
  return c;
}

}  // namespace

MultiPositionJobResult calib_multi_position(const MultiPositionRequest& q) {
  if (!q.store.empty() && q.serial.empty()) throw RequestError("serial", "required when storing the result");
  io::ImuRecording rec = read_imu(q.input);
  MultiPositionJobResult out;
  out.format = resolve_imu_format(q.input.format, q.input.file);
  out.threshold_multiplier = q.threshold_multiplier;
  const bool uniform = q.uniform_dt || (out.format == "mpu6050" && !q.actual_dt);
  if (uniform) io::make_uniform_time(rec);
  calib::MultiPositionOptions o = fit_options(q, out.format, rec.name);
  o.fit_gyro = !q.no_gyro && !rec.gyro.empty();
  if (q.progress) q.progress(fmt::format("calib multi-position: {} samples from {}", rec.t_s.size(), rec.name), 0, 0);
  calib::MultiPositionResult& r = out.fit;
  if (q.more.empty())
    r = calib::calibrate_multi_position(rec.t_s, rec.acc, o.fit_gyro ? rec.gyro : std::vector<Eigen::Vector3d>{}, o);
  else
    pool_more(q, uniform, rec, o, r);
  nlohmann::json& j = out.report;
  j = io::multi_position_json(r, o);
  j["source"] = rec.name;
  j["format"] = out.format;
  j["time_base"] = uniform ? "sample index x mean dt" : "recorded timestamps";
  if (!q.compare_acc_calib.empty()) j["accelerometer"]["cross_check"] = compare(q.compare_acc_calib, r.acc.model, r, true, q.g);
  if (!q.compare_gyro_calib.empty() && r.has_gyro)
    j["gyroscope"]["cross_check"] = compare(q.compare_gyro_calib, r.gyro.model, r, false, q.g);
  if (!q.write_calib.empty()) {
    io::write_imu_tk_calib(q.write_calib + "_acc.calib", r.acc.model);
    if (r.has_gyro) io::write_imu_tk_calib(q.write_calib + "_gyro.calib", r.gyro.model);
  }
  if (!q.store.empty()) {
    std::vector<io::SourceRecording> src{io::describe_source(q.input.file, "multi-position")};
    if (!q.input.gyro_file.empty()) src.push_back(io::describe_source(q.input.gyro_file, "multi-position gyro"));
    io::CalibrationRecord cr = io::multi_position_record(r, q.serial, q.profile, src);
    cr.notes.push_back("time base: " + j["time_base"].get<std::string>() + "; gravity " + std::to_string(q.g) + " m/s^2");
    out.calibration_id = io::CalibrationStore(q.store).save(cr);
    j["calibration_id"] = out.calibration_id;
    if (q.progress) q.progress("stored calibration " + out.calibration_id, 0, 0);
  }
  if (!q.plot_dir.empty()) {
    const auto files = io::multi_position_plots(q.plot_dir, r, rec.t_s, q.g, fs::path(q.input.file).filename().string());
    for (const auto& f : files) {
      out.figures.push_back(f.string());
      j["figures"].push_back(f.string());
    }
  }
  out.options = o;
  return out;
}

}  // namespace memsnav::app
