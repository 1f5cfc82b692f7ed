// `memsnav calib ...`: calibrations beyond the report's simple formulas (helper H1's `calibrate` has
// those): multi-position IMU (imu_tk method), +-1 g tumble / six-position, rate table, temperature
// compensation, applying a stored calibration, and synthetic recordings to try them on.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "command.hpp"
#include "memsnav/calib/multi_position.hpp"
#include "memsnav/calib/rate_table.hpp"
#include "memsnav/calib/thermal.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/table_reader.hpp"

namespace fs = std::filesystem;
using namespace memsnav;
using memsnav::units::deg_to_rad;
using memsnav::units::rad_to_deg;

namespace {

std::vector<std::string> split_cols(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(tok);
  return out;
}

Eigen::Vector3d vec3(const std::vector<double>& v, const std::string& what) {
  if (v.size() == 1) return Eigen::Vector3d::Constant(v[0]);
  if (v.size() == 3) return {v[0], v[1], v[2]};
  throw InputError("<command line>", 0, what, "give 1 or 3 values");
}

struct RecordingArgs {
  std::string file, gyro_file, format = "auto", t_col = "t_s", acc_cols, gyro_cols, temp_col;
  void add(CLI::App* c, bool need_gyro_opts = true) {
    c->add_option("file", file, "Recording: imu_tk accelerometer .mat text, MPU6050 CSV, or CSV")->required();
    if (need_gyro_opts) c->add_option("--gyro-file", gyro_file, "imu_tk gyro .mat text (same timestamps)");
    c->add_option("--format", format, "imu_tk | mpu6050 | csv | auto (default auto: .mat -> imu_tk, acc_x_g column -> mpu6050)");
    c->add_option("--t-col", t_col, "CSV time column, s (default t_s)");
    c->add_option("--acc-cols", acc_cols, "CSV accelerometer columns x,y,z (raw counts or any unit)");
    if (need_gyro_opts) c->add_option("--gyro-cols", gyro_cols, "CSV gyro columns x,y,z (raw counts or any unit)");
  }
  std::string resolved_format() const {
    if (format != "auto") return format;
    if (fs::path(file).extension() == ".mat") return "imu_tk";
    io::TableReader r(file);
    return r.column_index("acc_x_g") ? "mpu6050" : "csv";
  }
  io::ImuRecording read() const {
    const std::string f = resolved_format();
    if (f == "imu_tk") return io::read_imu_tk(file, gyro_file);
    if (f == "mpu6050") return io::read_mpu6050(file);
    if (f == "csv") {
      if (acc_cols.empty()) throw InputError(file, 0, "", "--acc-cols is required for --format csv");
      return io::read_imu_csv(file, t_col, split_cols(acc_cols), split_cols(gyro_cols), temp_col);
    }
    throw InputError("<command line>", 0, "--format", "unknown format '" + f + "' (imu_tk, mpu6050, csv)");
  }
};

void print_model(const char* name, const calib::TriadModel& m, const char* kunit) {
  std::cout << fmt::format("{} T (misalignment, dimensionless):\n", name);
  for (int r = 0; r < 3; ++r) std::cout << fmt::format("  {:12.7f} {:12.7f} {:12.7f}\n", m.T(r, 0), m.T(r, 1), m.T(r, 2));
  std::cout << fmt::format("{} K ({}): {:.7g} {:.7g} {:.7g}\n", name, kunit, m.K(0), m.K(1), m.K(2));
  std::cout << fmt::format("{} b (raw units): {:.2f} {:.2f} {:.2f}\n", name, m.b(0), m.b(1), m.b(2));
}

// ----------------------------------------------------------------------------------------- multi-position
struct MpArgs {
  RecordingArgs rec;
  double g = 9.81744, init_s = 50.0, thr = 6.0, window_s = 1.0, min_static_s = 1.0, trim_s = 0.0;
  std::vector<double> acc_bias, acc_scale, gyro_scale;
  bool no_gyro = false, actual_dt = false, uniform_dt = false, json = false;
  std::string plot_dir, store, serial, profile, write_calib, cmp_acc, cmp_gyro;
  std::size_t min_poses = 12;
  std::vector<std::string> more;
};

void run_multi_position(const MpArgs& a) {
  io::ImuRecording rec = a.rec.read();
  const std::string fmt_name = a.rec.resolved_format();
  const bool uniform = a.uniform_dt || (fmt_name == "mpu6050" && !a.actual_dt);
  if (uniform) io::make_uniform_time(rec);
  calib::MultiPositionOptions o;
  o.gravity_mps2 = a.g;
  o.detect.init_interval_s = a.init_s;
  o.detect.threshold_multiplier = a.thr;
  o.detect.window_s = a.window_s;
  o.detect.min_duration_s = a.min_static_s;
  o.detect.trim_s = a.trim_s;
  o.detect.source_name = rec.name;
  o.min_poses = a.min_poses;
  if (!a.acc_bias.empty()) {
    o.acc_init_bias_set = true;
    o.acc_init_bias = vec3(a.acc_bias, "--acc-init-bias");
  } else if (fmt_name == "imu_tk") {
    o.acc_init_bias_set = true;  // the publisher's example: 16-bit offset binary
    o.acc_init_bias = Eigen::Vector3d::Constant(32768.0);
  }
  if (!a.acc_scale.empty()) {
    o.acc_init_scale_set = true;
    o.acc_init_scale = vec3(a.acc_scale, "--acc-init-scale");
  }
  if (!a.gyro_scale.empty())
    o.gyro_init_scale = vec3(a.gyro_scale, "--gyro-init-scale");
  else if (fmt_name == "imu_tk")
    o.gyro_init_scale = Eigen::Vector3d::Constant(1.0 / 6258.0);
  else if (fmt_name == "mpu6050")  // dps, X sign flipped (SOURCE.txt)
    o.gyro_init_scale = Eigen::Vector3d(-deg_to_rad(1.0), deg_to_rad(1.0), deg_to_rad(1.0));
  o.fit_gyro = !a.no_gyro && !rec.gyro.empty();
  std::cerr << "calib multi-position: " << rec.t_s.size() << " samples from " << rec.name << "\n";
  calib::MultiPositionResult r;
  if (a.more.empty()) {
    r = calib::calibrate_multi_position(rec.t_s, rec.acc, o.fit_gyro ? rec.gyro : std::vector<Eigen::Vector3d>{}, o);
  } else {
    // Several recordings: static poses detected per file (each with its own initial interval and
    // threshold), pooled for the accelerometer fit; no gyro fit (rotations between files are unknown).
    o.fit_gyro = false;
    r.detection = calib::detect_static_intervals(rec.t_s, rec.acc, o.detect);
    for (const auto& extra : a.more) {
      RecordingArgs ra = a.rec;
      ra.file = extra;
      ra.gyro_file.clear();
      io::ImuRecording e = ra.read();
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
      std::cerr << "  + " << de.intervals.size() << " static poses from " << e.name << "\n";
    }
    r.acc = calib::fit_accelerometer(rec.t_s, rec.acc, r.detection.intervals, o);
  }
  nlohmann::json j = io::multi_position_json(r, o);
  j["source"] = rec.name;
  j["format"] = fmt_name;
  j["time_base"] = uniform ? "sample index x mean dt" : "recorded timestamps";
  // Cross-check against imu_tk .calib files.
  auto compare = [&](const std::string& path, const calib::TriadModel& mine, const char* key) {
    const calib::TriadModel t = io::read_imu_tk_calib(path);
    nlohmann::json c = {{"file", path}, {"model", io::to_json(t)},
                        {"max_abs_T_difference", (t.T - mine.T).cwiseAbs().maxCoeff()},
                        {"max_rel_K_difference", (mine.K.cwiseQuotient(t.K) - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff()},
                        {"max_abs_b_difference_counts", (t.b - mine.b).cwiseAbs().maxCoeff()}};
    if (std::string(key) == "accelerometer") {
      std::vector<Eigen::Vector3d> v;
      for (const auto& p : r.acc.poses) v.push_back(t.apply(p.raw_mean));
      const auto st = calib::norm_stats(v, a.g);
      c["gravity_norm_residual_on_our_poses"] = {{"mean_abs_mps2", st.mean_abs}, {"rms_mps2", st.rms}, {"max_abs_mps2", st.max_abs}};
    }
    j[key]["cross_check"] = c;
  };
  if (!a.cmp_acc.empty()) compare(a.cmp_acc, r.acc.model, "accelerometer");
  if (!a.cmp_gyro.empty() && r.has_gyro) compare(a.cmp_gyro, r.gyro.model, "gyroscope");
  if (!a.write_calib.empty()) {
    io::write_imu_tk_calib(a.write_calib + "_acc.calib", r.acc.model);
    if (r.has_gyro) io::write_imu_tk_calib(a.write_calib + "_gyro.calib", r.gyro.model);
  }
  if (!a.store.empty()) {
    if (a.serial.empty()) throw InputError("<command line>", 0, "--serial", "--store needs --serial");
    std::vector<io::SourceRecording> src{io::describe_source(a.rec.file, "multi-position")};
    if (!a.rec.gyro_file.empty()) src.push_back(io::describe_source(a.rec.gyro_file, "multi-position gyro"));
    io::CalibrationRecord cr = io::multi_position_record(r, a.serial, a.profile, src);
    cr.notes.push_back("time base: " + j["time_base"].get<std::string>() + "; gravity " + std::to_string(a.g) + " m/s^2");
    const std::string id = io::CalibrationStore(a.store).save(cr);
    j["calibration_id"] = id;
    std::cerr << "stored calibration " << id << "\n";
  }
  if (!a.plot_dir.empty()) {
    const auto files = io::multi_position_plots(a.plot_dir, r, rec.t_s, a.g, fs::path(a.rec.file).filename().string());
    for (const auto& f : files) j["figures"].push_back(f.string());
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  const auto& acc = r.acc;
  std::cout << fmt::format("static poses detected: {} (threshold {:.4g} x initial-interval variance measure {:.4g} raw^2)\n",
                           acc.poses.size(), a.thr, r.detection.init_measure);
  std::cout << fmt::format("coverage: eigenvalues of mean u u^T {:.3f} {:.3f} {:.3f} (ratio {:.3f}); axis up/down poses x {}/{} y {}/{} z {}/{}\n",
                           acc.coverage.eigenvalues(0), acc.coverage.eigenvalues(1), acc.coverage.eigenvalues(2),
                           acc.coverage.ratio, acc.coverage.positive_per_axis(0), acc.coverage.negative_per_axis(0),
                           acc.coverage.positive_per_axis(1), acc.coverage.negative_per_axis(1),
                           acc.coverage.positive_per_axis(2), acc.coverage.negative_per_axis(2));
  std::cout << fmt::format("| |a| - g | before: mean {:.4f} RMS {:.4f} max {:.4f} m/s^2\n", acc.before.mean_abs, acc.before.rms, acc.before.max_abs);
  std::cout << fmt::format("| |a| - g | after:  mean {:.5f} RMS {:.5f} max {:.5f} m/s^2 ({:.3f} mg RMS)\n", acc.after.mean_abs,
                           acc.after.rms, acc.after.max_abs, units::mps2_to_mg(acc.after.rms));
  std::cout << fmt::format("accelerometer fit: {} iterations, condition number {:.3g}, sigma {:.3g} m/s^2\n", acc.iterations,
                           acc.diagnostics.condition_number, acc.diagnostics.sigma);
  print_model("acc", acc.model, "m/s^2 per raw unit");
  std::cout << fmt::format("acc bias std (raw units): {:.3f} {:.3f} {:.3f}\n", acc.diagnostics.param_std(6),
                           acc.diagnostics.param_std(7), acc.diagnostics.param_std(8));
  if (r.has_gyro) {
    std::cout << fmt::format("gyro: {} rotations; gravity-direction residual RMS before {:.3f} deg, after {:.4f} deg; condition number {:.3g}\n",
                             r.gyro.residual_after_rad.size(), rad_to_deg(r.gyro.rms_before_rad),
                             rad_to_deg(r.gyro.rms_after_rad), r.gyro.diagnostics.condition_number);
    print_model("gyro", r.gyro.model, "rad/s per raw unit");
  }
  if (j["accelerometer"].contains("cross_check")) {
    const auto& c = j["accelerometer"]["cross_check"];
    std::cout << fmt::format("cross-check acc vs {}: max |dT| {:.2e}, max |dK/K| {:.2e}, max |db| {:.2f} raw; its | |a| - g | RMS on our poses {:.5f} m/s^2\n",
                             c["file"].get<std::string>(), c["max_abs_T_difference"].get<double>(),
                             c["max_rel_K_difference"].get<double>(), c["max_abs_b_difference_counts"].get<double>(),
                             c["gravity_norm_residual_on_our_poses"]["rms_mps2"].get<double>());
  }
  if (r.has_gyro && j["gyroscope"].contains("cross_check")) {
    const auto& c = j["gyroscope"]["cross_check"];
    std::cout << fmt::format("cross-check gyro vs {}: max |dT| {:.2e}, max |dK/K| {:.2e}, max |db| {:.2f} raw\n",
                             c["file"].get<std::string>(), c["max_abs_T_difference"].get<double>(),
                             c["max_rel_K_difference"].get<double>(), c["max_abs_b_difference_counts"].get<double>());
  }
  if (j.contains("calibration_id")) std::cout << "calibration id: " << j["calibration_id"].get<std::string>() << "\n";
  if (j.contains("figures"))
    for (const auto& f : j["figures"]) std::cout << "figure: " << f.get<std::string>() << "\n";
}

void add_multi_position(CLI::App& parent) {
  auto a = std::make_shared<MpArgs>();
  auto* c = parent.add_subcommand("multi-position",
                                  "Accelerometer (9 params) + gyro (12 params) calibration from static poses, imu_tk method");
  a->rec.add(c);
  c->add_option("--g", a->g, "Local gravity magnitude, m/s^2 (default 9.81744)");
  c->add_option("--init-interval-s", a->init_s, "Still interval at the start, s (default 50)");
  c->add_option("--threshold-multiplier", a->thr, "Static threshold = this x initial-interval variance (default 6)");
  c->add_option("--window-s", a->window_s, "Variance window, s (default 1)");
  c->add_option("--min-static-s", a->min_static_s, "Shortest static pose kept, s (default 1)");
  c->add_option("--trim-s", a->trim_s, "Trim from both ends of each static pose, s (default 0)");
  c->add_option("--more", a->more, "More recordings (same format) whose static poses are pooled for the accelerometer fit (disables the gyro fit)");
  c->add_option("--min-poses", a->min_poses, "Fewer static poses is an error (default 12, never below 9)");
  c->add_option("--acc-init-bias", a->acc_bias, "Initial accelerometer bias, raw units (1 or 3 values; default imu_tk 32768, else mid-range of the poses)")->delimiter(',');
  c->add_option("--acc-init-scale", a->acc_scale, "Initial accelerometer scale, m/s^2 per raw unit (default g / mean |raw - b0|)")->delimiter(',');
  c->add_option("--gyro-init-scale", a->gyro_scale, "Initial gyro scale, rad/s per raw unit (default imu_tk 1/6258, mpu6050 -pi/180,pi/180,pi/180, else 1)")->delimiter(',');
  c->add_flag("--no-gyro", a->no_gyro, "Fit the accelerometer only");
  c->add_flag("--uniform-dt", a->uniform_dt, "Integrate with sample index x mean dt (default for mpu6050)");
  c->add_flag("--actual-dt", a->actual_dt, "Integrate with the recorded timestamps even for mpu6050");
  c->add_flag("--json", a->json, "Print the full result as JSON");
  c->add_option("--plot", a->plot_dir, "Write figures (PNG) into this folder");
  c->add_option("--store", a->store, "Calibration store root (versioned <serial>/<timestamp>_multi-position.yaml)");
  c->add_option("--serial", a->serial, "Sensor serial for --store");
  c->add_option("--profile", a->profile, "Profile name recorded with the calibration");
  c->add_option("--write-calib", a->write_calib, "Also write imu_tk-format PREFIX_acc.calib / PREFIX_gyro.calib");
  c->add_option("--compare-acc-calib", a->cmp_acc, "imu_tk .calib to cross-check the accelerometer result against");
  c->add_option("--compare-gyro-calib", a->cmp_gyro, "imu_tk .calib to cross-check the gyro result against");
  c->callback([a] { run_multi_position(*a); });
}

// ------------------------------------------------------------------------------------------------ apply
struct ApplyArgs {
  RecordingArgs rec;
  std::string store, calibration, out;
  bool uniform_dt = false, integrate = false;
  double bias_s = 0.0;
};

void run_apply(const ApplyArgs& a) {
  io::CalibrationRecord cr;
  std::string id = a.calibration;
  if (!a.store.empty()) {
    cr = io::CalibrationStore(a.store).load(a.calibration);
  } else {
    cr = io::read_calibration(a.calibration);
  }
  const calib::TriadModel am = io::triad_from_record(cr, "acc", a.calibration);
  const bool has_g = cr.matrices.count("gyro_T") > 0;
  calib::TriadModel gm;
  if (has_g) gm = io::triad_from_record(cr, "gyro", a.calibration);
  io::ImuRecording rec = a.rec.read();
  const bool uniform = a.uniform_dt || a.rec.resolved_format() == "mpu6050";
  if (uniform) io::make_uniform_time(rec);
  const bool gyro = has_g && !rec.gyro.empty();
  // Optional: re-estimate the gyro bias from the first bias_s seconds of this recording (turn-on bias).
  if (gyro && a.bias_s > 0.0) {
    std::size_t n = 0;
    while (n < rec.t_s.size() && rec.t_s[n] - rec.t_s.front() < a.bias_s) ++n;
    gm.b = calib::interval_mean(rec.gyro, {0, std::max<std::size_t>(n, 1)});
  }
  std::ostringstream os;
  os << "# calibration_id: " << id << "\n# calibration_method: " << cr.method << "\n# sensor_serial: " << cr.sensor_serial
     << "\n# source: " << rec.name << "\n# time_base: " << (uniform ? "sample index x mean dt" : "recorded") << "\n";
  if (gyro && a.bias_s > 0.0) os << "# gyro_bias_from_first_s: " << a.bias_s << "\n";
  os << "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2";
  if (gyro) os << ",gyro_x_radps,gyro_y_radps,gyro_z_radps";
  os << "\n";
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d sum_axis = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) {
    const Eigen::Vector3d f = am.apply(rec.acc[i]);
    os << fmt::format("{:.6f},{:.6f},{:.6f},{:.6f}", rec.t_s[i], f(0), f(1), f(2));
    if (gyro) {
      const Eigen::Vector3d w = gm.apply(rec.gyro[i]);
      os << fmt::format(",{:.7f},{:.7f},{:.7f}", w(0), w(1), w(2));
      if (i + 1 < rec.t_s.size()) {
        const Eigen::Vector3d th = w * (rec.t_s[i + 1] - rec.t_s[i]);
        sum_axis += th;
        if (th.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(th.norm(), th.normalized()));
      }
    }
    os << "\n";
  }
  if (!a.out.empty()) {
    io::write_file_atomic(a.out, os.str());
    std::cout << "wrote " << rec.t_s.size() << " calibrated samples to " << a.out << " (calibration " << id << ")\n";
  }
  if (a.integrate && gyro)
    std::cout << fmt::format("integrated gyro, per body axis (sum w dt): x {:.1f} y {:.1f} z {:.1f} deg; net rotation {:.1f} deg\n",
                             rad_to_deg(sum_axis(0)), rad_to_deg(sum_axis(1)), rad_to_deg(sum_axis(2)),
                             rad_to_deg(Eigen::AngleAxisd(q).angle()));
}

void add_apply(CLI::App& parent) {
  auto a = std::make_shared<ApplyArgs>();
  auto* c = parent.add_subcommand("apply", "Apply a stored multi-position calibration to a recording (output CSV in m/s^2, rad/s)");
  a->rec.add(c);
  c->add_option("--calibration", a->calibration, "Calibration id (with --store) or path to a calibration YAML")->required();
  c->add_option("--store", a->store, "Calibration store root");
  c->add_option("--out", a->out, "Output CSV (its '# calibration_id:' line records what was applied)");
  c->add_flag("--uniform-dt", a->uniform_dt, "Use sample index x mean dt (default for mpu6050)");
  c->add_flag("--integrate", a->integrate, "Print the integrated rotation of the calibrated gyro, deg");
  c->add_option("--gyro-bias-from-first-s", a->bias_s, "Re-estimate the gyro bias from the first N s of this recording, s");
  c->callback([a] { run_apply(*a); });
}

// ------------------------------------------------------------------------------------------- still-bias
// When the poses cannot determine the 9/12-parameter model (e.g. the MPU6050 set: three orientations),
// the defensible calibration is the gyro bias from a still recording with nominal scales.
struct StillArgs {
  RecordingArgs rec;
  std::vector<double> acc_scale, gyro_scale;
  std::string store, serial, profile;
};

void run_still_bias(const StillArgs& a) {
  const io::ImuRecording rec = a.rec.read();
  const std::string f = a.rec.resolved_format();
  calib::TriadModel am, gm;
  am.K = !a.acc_scale.empty() ? vec3(a.acc_scale, "--acc-scale")
                              : Eigen::Vector3d::Constant(f == "mpu6050" ? units::kStandardGravity : 1.0);
  am.b.setZero();
  gm.K = !a.gyro_scale.empty() ? vec3(a.gyro_scale, "--gyro-scale")
         : f == "mpu6050"      ? Eigen::Vector3d(-deg_to_rad(1.0), deg_to_rad(1.0), deg_to_rad(1.0))
                               : Eigen::Vector3d::Ones();
  if (rec.gyro.empty()) throw InputError(rec.name, 0, "", "recording has no gyro columns");
  gm.b = calib::interval_mean(rec.gyro, {0, rec.gyro.size()});
  Eigen::Vector3d sd = Eigen::Vector3d::Zero();
  for (const auto& g : rec.gyro) sd += (g - gm.b).cwiseAbs2();
  sd = (sd / static_cast<double>(std::max<std::size_t>(rec.gyro.size() - 1, 1))).cwiseSqrt();
  const Eigen::Vector3d am_mean = calib::interval_mean(rec.acc, {0, rec.acc.size()});
  std::cout << fmt::format("{} samples, {:.1f} s\n", rec.t_s.size(), rec.t_s.back() - rec.t_s.front());
  std::cout << fmt::format("gyro bias (raw units): {:.4f} {:.4f} {:.4f}  = {:.4f} {:.4f} {:.4f} deg/s after scale; sample std {:.3f} {:.3f} {:.3f} raw\n",
                           gm.b(0), gm.b(1), gm.b(2), rad_to_deg(gm.K(0) * gm.b(0)), rad_to_deg(gm.K(1) * gm.b(1)),
                           rad_to_deg(gm.K(2) * gm.b(2)), sd(0), sd(1), sd(2));
  std::cout << fmt::format("accelerometer mean (raw): {:.5f} {:.5f} {:.5f}, |mean| {:.5f} raw = {:.4f} m/s^2 with the nominal scale\n",
                           am_mean(0), am_mean(1), am_mean(2), am_mean.norm(), am.apply(am_mean).norm());
  if (!a.store.empty()) {
    if (a.serial.empty()) throw InputError("<command line>", 0, "--serial", "--store needs --serial");
    io::CalibrationRecord cr;
    cr.sensor_serial = a.serial;
    cr.profile = a.profile;
    cr.method = "still-bias";
    cr.sources.push_back(io::describe_source(a.rec.file, "still"));
    const char* ax[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) cr.parameters.emplace_back(std::string("gyro_bias_") + ax[k] + "_counts", gm.b(k));
    for (int k = 0; k < 3; ++k) cr.parameters.emplace_back(std::string("gyro_scale_") + ax[k] + "_radps_per_count", gm.K(k));
    cr.matrices["acc_T"] = am.T;
    cr.matrices["acc_K"] = am.K;
    cr.matrices["acc_b"] = am.b;
    cr.matrices["gyro_T"] = gm.T;
    cr.matrices["gyro_K"] = gm.K;
    cr.matrices["gyro_b"] = gm.b;
    cr.notes.push_back("gyro bias = mean of a still recording; scales nominal (not fitted); model y = T K (raw - b)");
    const std::string id = io::CalibrationStore(a.store).save(cr);
    std::cout << "calibration id: " << id << "\n";
  }
}

void add_still_bias(CLI::App& parent) {
  auto a = std::make_shared<StillArgs>();
  auto* c = parent.add_subcommand("still-bias", "Gyro bias from a still recording with nominal scales (store it for `calib apply`)");
  a->rec.add(c);
  c->add_option("--acc-scale", a->acc_scale, "Nominal accelerometer scale, m/s^2 per raw unit (default mpu6050 9.80665, else 1)")->delimiter(',');
  c->add_option("--gyro-scale", a->gyro_scale, "Nominal gyro scale, rad/s per raw unit (default mpu6050 -pi/180,pi/180,pi/180, else 1)")->delimiter(',');
  c->add_option("--store", a->store, "Calibration store root");
  c->add_option("--serial", a->serial, "Sensor serial for --store");
  c->add_option("--profile", a->profile, "Profile name recorded with the calibration");
  c->callback([a] { run_still_bias(*a); });
}

// ----------------------------------------------------------------------------------------------- tumble
struct TumbleArgs {
  std::vector<double> plus, minus, zero;
  std::vector<std::string> positions;
  std::string format = "auto", acc_cols, t_col = "t_s", unit = "V";
  bool json = false;
};

Eigen::Vector3d axis_dir(const std::string& s, const std::string& where) {
  static const std::map<std::string, Eigen::Vector3d> m = {
      {"+x", {1, 0, 0}}, {"-x", {-1, 0, 0}}, {"+y", {0, 1, 0}}, {"-y", {0, -1, 0}}, {"+z", {0, 0, 1}}, {"-z", {0, 0, -1}}};
  const auto it = m.find(s);
  if (it == m.end()) throw InputError("<command line>", 0, where, "orientation must be one of +x -x +y -y +z -z (got '" + s + "')");
  return it->second;
}

void run_tumble(const TumbleArgs& a) {
  nlohmann::json j;
  if (!a.plus.empty() || !a.minus.empty()) {
    if (!a.zero.empty() && a.zero.size() != a.plus.size())
      throw InputError("<command line>", 0, "--zero", "give one 0 g reading per axis or none");
    const auto ax = calib::tumble_axes(a.plus, a.minus, "<command line>");
    const char* nm[3] = {"x", "y", "z"};
    for (std::size_t i = 0; i < ax.size(); ++i) {
      const double mism = a.zero.empty() ? std::nan("") : a.zero[i] - ax[i].bias;
      j["axes"].push_back({{"axis", nm[i]}, {"scale_per_g", ax[i].scale_per_g}, {"bias", ax[i].bias},
                           {"zero_g_minus_midpoint", std::isfinite(mism) ? nlohmann::json(mism) : nlohmann::json()},
                           {"unit", a.unit}});
      if (!a.json)
        std::cout << fmt::format("axis {}: SF = (V+g - V-g)/2 = {:.4f} {}/g, bias = (V+g + V-g)/2 = {:.4f} {}{}\n", nm[i],
                                 ax[i].scale_per_g, a.unit, ax[i].bias, a.unit,
                                 std::isfinite(mism) ? fmt::format(", 0 g reading - bias = {:+.4f} {}", mism, a.unit) : "");
    }
  }
  if (!a.positions.empty()) {
    std::vector<Eigen::Vector3d> v, f;
    for (const auto& p : a.positions) {
      const auto eq = p.rfind('=');
      if (eq == std::string::npos) throw InputError("<command line>", 0, "--position", "expected FILE=+z style, got '" + p + "'");
      RecordingArgs r;
      r.file = p.substr(0, eq);
      r.format = a.format;
      r.acc_cols = a.acc_cols;
      r.t_col = a.t_col;
      const io::ImuRecording rec = r.read();
      const Eigen::Vector3d m = calib::interval_mean(rec.acc, {0, rec.acc.size()});
      Eigen::Vector3d sd = Eigen::Vector3d::Zero();
      for (const auto& x : rec.acc) sd += (x - m).cwiseAbs2();
      sd = (sd / static_cast<double>(std::max<std::size_t>(rec.acc.size() - 1, 1))).cwiseSqrt();
      const Eigen::Vector3d d = axis_dir(p.substr(eq + 1), "--position");
      v.push_back(m);
      f.push_back(d);
      const int k = d.cwiseAbs().maxCoeff() == std::abs(d(0)) ? 0 : (std::abs(d(1)) > 0 ? 1 : 2);
      j["positions"].push_back({{"file", r.file}, {"up_axis", p.substr(eq + 1)}, {"samples", rec.acc.size()},
                                {"mean", {m(0), m(1), m(2)}}, {"std", {sd(0), sd(1), sd(2)}}, {"norm", m.norm()},
                                {"reading_on_up_axis", m(k)}});
      if (!a.json)
        std::cout << fmt::format("{} ({} up, {} samples): mean {:.5f} {:.5f} {:.5f}, |mean| {:.5f}, on the up axis {:+.5f} (raw units)\n",
                                 r.file, p.substr(eq + 1), rec.acc.size(), m(0), m(1), m(2), m.norm(), m(k));
    }
    if (v.size() >= 4) {
      const auto s = calib::six_position_fit(v, f, "<positions>");
      j["six_position"] = {{"M_per_g", {{s.M(0, 0), s.M(0, 1), s.M(0, 2)}, {s.M(1, 0), s.M(1, 1), s.M(1, 2)}, {s.M(2, 0), s.M(2, 1), s.M(2, 2)}}},
                           {"bias", {s.bias(0), s.bias(1), s.bias(2)}}, {"rms_residual", s.rms_residual},
                           {"condition_number", s.condition_number}};
      if (!a.json)
        std::cout << fmt::format("six-position fit: scale {:.5f} {:.5f} {:.5f} per g, bias {:.5f} {:.5f} {:.5f}, residual RMS {:.3g}, cond {:.3g}\n",
                                 s.scale_per_g(0), s.scale_per_g(1), s.scale_per_g(2), s.bias(0), s.bias(1), s.bias(2),
                                 s.rms_residual, s.condition_number);
    } else if (!a.json) {
      std::cout << "(" << v.size() << " positions: a six-position fit needs >= 4 spanning ones; shown as a 1 g check only)\n";
    }
  }
  if (a.plus.empty() && a.positions.empty())
    throw InputError("<command line>", 0, "", "give --plus/--minus readings or --position FILE=AXIS recordings");
  if (a.json) std::cout << j.dump(2) << "\n";
}

void add_tumble(CLI::App& parent) {
  auto a = std::make_shared<TumbleArgs>();
  auto* c = parent.add_subcommand("tumble", "+-1 g tumble (1-3 axes) and six-position least squares with cross-axis terms");
  c->add_option("--plus", a->plus, "Readings with each axis along +1 g, one per axis (comma list)")->delimiter(',');
  c->add_option("--minus", a->minus, "Readings with each axis along -1 g, one per axis")->delimiter(',');
  c->add_option("--zero", a->zero, "Optional 0 g readings, one per axis")->delimiter(',');
  c->add_option("--unit", a->unit, "Unit of the readings, for printing (default V)");
  c->add_option("--position", a->positions, "Static recording and which sensor axis pointed up: FILE=+z (repeatable)");
  c->add_option("--format", a->format, "Recording format for --position: mpu6050 | csv | imu_tk | auto");
  c->add_option("--acc-cols", a->acc_cols, "CSV accelerometer columns x,y,z for --position");
  c->add_option("--t-col", a->t_col, "CSV time column (default t_s)");
  c->add_flag("--json", a->json, "JSON output");
  c->callback([a] { run_tumble(*a); });
}

// ------------------------------------------------------------------------------------------- rate table
struct RateArgs {
  std::string file, col, t_col = "t_s", accel_col, plot_dir;
  std::vector<double> rates_dps;
  double nominal_mV_per_dps = 0.0, step_dps = 0.0, volts_per_count = 0.0, fs_dps = 0.0, zero_output = std::nan("");
  double window_s = 1.0, thr = 3.0, min_plateau_s = 3.0, trim_s = 0.5;
  bool json = false;
};

void run_rate_table(const RateArgs& a) {
  io::TableReader r(a.file);
  const std::size_t it = r.require_column(a.t_col), iy = r.require_column(a.col);
  std::optional<std::size_t> ia;
  if (!a.accel_col.empty()) ia = r.require_column(a.accel_col);
  std::vector<double> t, y, acc, row;
  while (r.next(row)) {
    t.push_back(row[it]);
    y.push_back(a.volts_per_count > 0 ? row[iy] * a.volts_per_count : row[iy]);
    if (ia) acc.push_back(row[*ia]);
  }
  const std::string unit = a.volts_per_count > 0 ? "V" : a.col + " units";
  calib::PlateauOptions po;
  po.window_s = a.window_s;
  po.threshold_multiplier = a.thr;
  po.min_duration_s = a.min_plateau_s;
  po.trim_s = a.trim_s;
  po.source_name = a.file;
  auto pl = calib::detect_rate_plateaus(t, y, po);
  std::cerr << "calib rate-table: " << pl.size() << " plateaus in " << a.file << "\n";
  if (!a.rates_dps.empty()) {
    std::vector<double> rr;
    for (double d : a.rates_dps) rr.push_back(deg_to_rad(d));
    calib::assign_rates(pl, rr, a.file);
  } else {
    if (!(a.nominal_mV_per_dps != 0.0) || !(a.step_dps > 0.0))
      throw InputError("<command line>", 0, "--rates", "give --rates, or --nominal-mV-per-dps and --rate-step-dps to assign them");
    double nominal = a.nominal_mV_per_dps * 1e-3 / deg_to_rad(1.0);  // V per rad/s
    if (unit != "V") throw InputError("<command line>", 0, "--volts-per-count", "nominal-SF assignment needs --volts-per-count");
    const double zero = std::isfinite(a.zero_output) ? a.zero_output : 2.5;
    calib::assign_rates_nominal(pl, nominal, deg_to_rad(a.step_dps), zero, a.file);
  }
  std::vector<double> rates, means, fsp;
  for (const auto& p : pl) {
    rates.push_back(p.rate_radps);
    means.push_back(p.mean);
    if (ia) {
      double sum = 0.0;
      for (std::size_t i = p.interval.begin; i < p.interval.end; ++i) sum += acc[i];
      fsp.push_back(sum / static_cast<double>(p.interval.size()));
    }
  }
  const auto res = calib::fit_rate_table(rates, means, fsp, deg_to_rad(a.fs_dps), a.file);
  const double k = deg_to_rad(1.0);  // per rad/s -> per deg/s
  nlohmann::json j;
  j["source"] = a.file;
  j["output_unit"] = unit;
  j["sf_per_dps"] = res.sf_per_radps * k;
  j["bias"] = res.bias;
  j["sf_pos_per_dps"] = std::isfinite(res.sf_pos_per_radps) ? nlohmann::json(res.sf_pos_per_radps * k) : nlohmann::json();
  j["sf_neg_per_dps"] = std::isfinite(res.sf_neg_per_radps) ? nlohmann::json(res.sf_neg_per_radps * k) : nlohmann::json();
  j["asymmetry_pct"] = std::isfinite(res.asymmetry_pct) ? nlohmann::json(res.asymmetry_pct) : nlohmann::json();
  j["max_nonlinearity_pct_fs"] = res.max_nonlinearity_pct_fs;
  j["full_scale_dps"] = rad_to_deg(res.full_scale_radps);
  if (res.has_g) {
    j["g_sensitivity_per_mps2"] = res.g_sensitivity_per_mps2;
    j["g_sensitivity_dps_per_g"] = rad_to_deg(res.g_sensitivity_radps_per_mps2) * units::kStandardGravity;
  }
  for (std::size_t i = 0; i < pl.size(); ++i)
    j["plateaus"].push_back({{"t_begin_s", pl[i].t_begin_s}, {"t_end_s", pl[i].t_end_s}, {"rate_dps", rad_to_deg(pl[i].rate_radps)},
                             {"mean", pl[i].mean}, {"std", pl[i].std}, {"residual", res.residual[i]},
                             {"linearity_pct_fs", res.linearity_pct_fs[i]}});
  if (!a.plot_dir.empty()) {
    fs::create_directories(a.plot_dir);
    io::PlotSeries pts{"plateau means", {}, {}, "points", {}, {}, "pt 7 ps 1.5"};
    io::PlotSeries fit{"least-squares line", {}, {}, "lines", {}, {}, "lc rgb '#cc0000'"};
    io::PlotSeries lin{"residual", {}, {}, "linespoints", {}, {}, "pt 7"};
    std::vector<std::size_t> idx(pl.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t p, std::size_t q) { return rates[p] < rates[q]; });
    for (auto i : idx) {
      pts.x.push_back(rad_to_deg(rates[i]));
      pts.y.push_back(means[i]);
      fit.x.push_back(rad_to_deg(rates[i]));
      fit.y.push_back(res.bias + res.sf_per_radps * rates[i]);
      lin.x.push_back(rad_to_deg(rates[i]));
      lin.y.push_back(res.linearity_pct_fs[i]);
    }
    io::PlotSpec p1{io::plot_text(fmt::format("Rate table: SF {:.4g} {}/(deg/s), asymmetry {:.3g} %", res.sf_per_radps * k, unit, res.asymmetry_pct)),
                    io::plot_text(a.file), "commanded rate (deg/s)", "output (" + unit + ")", false, false, false, "top left", {pts, fit}};
    io::PlotSpec p2{"Linearity residual", io::plot_text(a.file), "commanded rate (deg/s)", "residual (% FS)", false, false, false, "top left", {lin}};
    const auto f = fs::path(a.plot_dir) / "rate_table.png";
    io::write_plot_grid(f, {p1, p2}, 2, 1, 1100, 900);
    j["figures"].push_back(f.string());
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  for (std::size_t i = 0; i < pl.size(); ++i)
    std::cout << fmt::format("plateau {:2d}: {:8.2f}-{:8.2f} s  rate {:+8.2f} deg/s  mean {:.6f} {}  std {:.2e}  residual {:+.3f} % FS\n", i,
                             pl[i].t_begin_s, pl[i].t_end_s, rad_to_deg(pl[i].rate_radps), pl[i].mean, unit, pl[i].std,
                             res.linearity_pct_fs[i]);
  std::cout << fmt::format("sensitivity {:.6g} {}/(deg/s), bias {:.6g} {}\n", res.sf_per_radps * k, unit, res.bias, unit);
  if (std::isfinite(res.asymmetry_pct))
    std::cout << fmt::format("SF+ {:.6g}  SF- {:.6g} {}/(deg/s), asymmetry {:+.3f} %\n", res.sf_pos_per_radps * k,
                             res.sf_neg_per_radps * k, unit, res.asymmetry_pct);
  std::cout << fmt::format("max nonlinearity {:.3f} % FS (FS {:.1f} deg/s)\n", res.max_nonlinearity_pct_fs, rad_to_deg(res.full_scale_radps));
  if (res.has_g)
    std::cout << fmt::format("g-sensitivity {:.4g} {}/(m/s^2) = {:.4g} (deg/s)/g\n", res.g_sensitivity_per_mps2, unit,
                             j["g_sensitivity_dps_per_g"].get<double>());
}

void add_rate_table(CLI::App& parent) {
  auto a = std::make_shared<RateArgs>();
  auto* c = parent.add_subcommand("rate-table", "Gyro rate-table calibration: plateaus, sensitivity, +- asymmetry, linearity, g-sensitivity");
  c->add_option("file", a->file, "CSV recording")->required();
  c->add_option("--col", a->col, "Gyro output column (counts or V)")->required();
  c->add_option("--t-col", a->t_col, "Time column, s (default t_s)");
  c->add_option("--rates", a->rates_dps, "Commanded rates in plateau order, deg/s (comma list)")->delimiter(',');
  c->add_option("--nominal-mV-per-dps", a->nominal_mV_per_dps, "Assign rates from a nominal sensitivity, mV/(deg/s)");
  c->add_option("--rate-step-dps", a->step_dps, "Rate grid for nominal assignment, deg/s");
  c->add_option("--zero-output-V", a->zero_output, "Output closest to zero rate for nominal assignment, V (default 2.5)");
  c->add_option("--volts-per-count", a->volts_per_count, "Convert counts to V (e.g. 5/1023 = 0.0048876)");
  c->add_option("--accel-col", a->accel_col, "Specific force along the tilt, m/s^2, for g-sensitivity");
  c->add_option("--fs-dps", a->fs_dps, "Full scale for % FS, deg/s (default max |rate|)");
  c->add_option("--window-s", a->window_s, "Plateau std window, s (default 1)");
  c->add_option("--threshold-multiplier", a->thr, "Plateau when window std < this x noise floor (default 3)");
  c->add_option("--min-plateau-s", a->min_plateau_s, "Shortest plateau, s (default 3)");
  c->add_option("--trim-s", a->trim_s, "Trim at both ends of a plateau, s (default 0.5)");
  c->add_option("--plot", a->plot_dir, "Write rate_table.png here");
  c->add_flag("--json", a->json, "JSON output");
  c->callback([a] { run_rate_table(*a); });
}

// ---------------------------------------------------------------------------------------------- thermal
struct ThermalArgs {
  std::string file, col, temp_col, temp_unit = "V", profile = "adxrs150", input_col, input_unit = "dps", plot_dir;
  double volts_per_count = 5.0 / 1023.0, min_span_K = 5.0, out_scale = 1.0;
  int order = 2, sf_order = 1;
  std::size_t decimate = 1;
  bool json = false;
};

void run_thermal(const ThermalArgs& a) {
  io::TableReader r(a.file);
  const std::size_t iy = r.require_column(a.col), iT = r.require_column(a.temp_col);
  std::optional<std::size_t> iu;
  if (!a.input_col.empty()) iu = r.require_column(a.input_col);
  std::optional<sensor::TemperatureSensor> ts;
  if (a.temp_unit == "V" || a.temp_unit == "counts") {
    const auto prof = io::load_profile(a.profile);
    if (!prof.temperature_sensor)
      throw InputError(a.profile, 0, "temperature_sensor", "profile has no temperature sensor: give --temp-unit degC or K");
    ts = *prof.temperature_sensor;
  } else if (a.temp_unit != "degC" && a.temp_unit != "K") {
    throw InputError("<command line>", 0, "--temp-unit", "must be V, counts, degC or K");
  }
  std::vector<double> T, u, y, row;
  std::size_t k = 0;
  while (r.next(row)) {
    if (k++ % std::max<std::size_t>(a.decimate, 1) != 0) continue;
    double tv = row[iT];
    if (a.temp_unit == "counts") tv = calib::temperature_from_volts(*ts, tv * a.volts_per_count);
    else if (a.temp_unit == "V") tv = calib::temperature_from_volts(*ts, tv);
    else if (a.temp_unit == "degC") tv = units::degC_to_K(tv);
    T.push_back(tv);
    y.push_back(row[iy] * a.out_scale);
    double in = iu ? row[*iu] : 0.0;
    if (a.input_unit == "dps") in = deg_to_rad(in);
    u.push_back(in);
  }
  calib::ThermalOptions o;
  o.bias_order = a.order;
  o.sf_order = a.sf_order;
  o.min_span_K = a.min_span_K;
  o.source_name = a.file;
  const calib::ThermalFit f = calib::fit_thermal(T, u, y, o);
  nlohmann::json j;
  j["source"] = a.file;
  j["samples"] = T.size();
  j["T_min_K"] = f.T_min_K;
  j["T_max_K"] = f.T_max_K;
  j["T_ref_K"] = f.T_ref_K;
  j["T_half_K"] = f.T_half_K;
  j["model"] = "y = sum b_k x^k + u sum s_k x^k, x = (T - T_ref)/T_half";
  for (Eigen::Index i = 0; i < f.bias_coeffs.size(); ++i) j["bias_coeffs"].push_back(f.bias_coeffs(i));
  for (Eigen::Index i = 0; i < f.sf_coeffs.size(); ++i) j["sf_coeffs_per_radps"].push_back(f.sf_coeffs(i));
  j["rms_before"] = f.rms_before;
  j["rms_after"] = f.rms_after;
  j["max_before"] = f.max_before;
  j["max_after"] = f.max_after;
  if (!a.plot_dir.empty()) {
    fs::create_directories(a.plot_dir);
    io::PlotSeries pts{"output (static samples)", {}, {}, "points", {}, {}, "pt 7 ps 0.3"};
    io::PlotSeries fit{"fitted bias b(T)", {}, {}, "lines", {}, {}, "lw 2 lc rgb '#cc0000'"};
    io::PlotSeries rb{"before (constant model)", {}, {}, "points", {}, {}, "pt 7 ps 0.3"};
    io::PlotSeries ra{"after (polynomial)", {}, {}, "points", {}, {}, "pt 7 ps 0.3 lc rgb '#cc0000'"};
    const double b0 = 0.0;
    (void)b0;
    const std::size_t step = std::max<std::size_t>(1, T.size() / 4000);
    // Order-0 reference for "before": bias and SF at the centre temperature.
    for (std::size_t i = 0; i < T.size(); i += step) {
      const double sfT = f.sf_coeffs.size() ? f.sf_at(T[i]) : 0.0;
      if (u[i] == 0.0) {
        pts.x.push_back(units::K_to_degC(T[i]));
        pts.y.push_back(y[i]);
      }
      rb.x.push_back(units::K_to_degC(T[i]));
      rb.y.push_back(y[i] - f.bias_at(f.T_ref_K) - (f.sf_coeffs.size() ? f.sf_at(f.T_ref_K) * u[i] : 0.0));
      ra.x.push_back(units::K_to_degC(T[i]));
      ra.y.push_back(y[i] - f.bias_at(T[i]) - sfT * u[i]);
    }
    for (int i = 0; i <= 100; ++i) {
      const double Tk = f.T_min_K + (f.T_max_K - f.T_min_K) * i / 100.0;
      fit.x.push_back(units::K_to_degC(Tk));
      fit.y.push_back(f.bias_at(Tk));
    }
    io::PlotSpec p1{fmt::format("Bias vs temperature (order {})", f.bias_order), io::plot_text(a.file), "temperature (degC)",
                    "output (" + a.col + ")", false, false, false, "top left", {pts, fit}};
    io::PlotSpec p2{fmt::format("Residual: RMS before {:.3g}, after {:.3g}", f.rms_before, f.rms_after), io::plot_text(a.file),
                    "temperature (degC)", "residual (" + a.col + ")", false, false, false, "top left", {rb, ra}};
    const auto fp = fs::path(a.plot_dir) / "thermal.png";
    io::write_plot_grid(fp, {p1, p2}, 2, 1, 1100, 900);
    j["figures"].push_back(fp.string());
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{} samples, temperature {:.2f} .. {:.2f} K ({:.2f} .. {:.2f} degC)\n", T.size(), f.T_min_K, f.T_max_K,
                           units::K_to_degC(f.T_min_K), units::K_to_degC(f.T_max_K));
  std::cout << "bias coefficients (output units, powers of x = (T - " << fmt::format("{:.2f}", f.T_ref_K) << " K)/"
            << fmt::format("{:.2f}", f.T_half_K) << " K):";
  for (Eigen::Index i = 0; i < f.bias_coeffs.size(); ++i) std::cout << fmt::format(" {:.6g}", f.bias_coeffs(i));
  std::cout << "\n";
  if (f.sf_coeffs.size()) {
    std::cout << "sensitivity coefficients (output units per rad/s):";
    for (Eigen::Index i = 0; i < f.sf_coeffs.size(); ++i) std::cout << fmt::format(" {:.6g}", f.sf_coeffs(i));
    std::cout << "\n";
  }
  std::cout << fmt::format("bias at T_min / T_ref / T_max: {:.6g} / {:.6g} / {:.6g}\n", f.bias_at(f.T_min_K), f.bias_at(f.T_ref_K),
                           f.bias_at(f.T_max_K));
  std::cout << fmt::format("residual RMS before {:.4g}, after {:.4g} (max {:.4g} -> {:.4g}) output units\n", f.rms_before,
                           f.rms_after, f.max_before, f.max_after);
}

void add_thermal(CLI::App& parent) {
  auto a = std::make_shared<ThermalArgs>();
  auto* c = parent.add_subcommand("thermal", "Fit bias (and sensitivity) vs temperature from a temperature-swept recording");
  c->add_option("file", a->file, "CSV recording")->required();
  c->add_option("--col", a->col, "Sensor output column")->required();
  c->add_option("--temp-col", a->temp_col, "Temperature column (gyro TEMP pin or temp_C)")->required();
  c->add_option("--temp-unit", a->temp_unit, "V | counts (TEMP pin via --profile) | degC | K (default V)");
  c->add_option("--profile", a->profile, "Profile with temperature_sensor for V/counts (default adxrs150)");
  c->add_option("--volts-per-count", a->volts_per_count, "ADC V per count for --temp-unit counts (default 5/1023)");
  c->add_option("--output-scale", a->out_scale, "Multiply the output column by this (e.g. V per count; default 1)");
  c->add_option("--input-col", a->input_col, "Applied rate column (rate table), for the sensitivity fit");
  c->add_option("--input-unit", a->input_unit, "dps | radps (default dps)");
  c->add_option("--order", a->order, "Bias polynomial order (default 2)");
  c->add_option("--sf-order", a->sf_order, "Sensitivity polynomial order (default 1)");
  c->add_option("--min-span-K", a->min_span_K, "Smallest temperature span accepted, K (default 5)");
  c->add_option("--decimate", a->decimate, "Use every N-th sample (default 1)");
  c->add_option("--plot", a->plot_dir, "Write thermal.png here");
  c->add_flag("--json", a->json, "JSON output");
  c->callback([a] { run_thermal(*a); });
}

// --------------------------------------------------------------------------------------------- simulate
struct SimArgs {
  std::string what, out;
  std::uint64_t seed = 1;
  std::size_t poses = 30;
};

void run_simulate(const SimArgs& a) {
  if (a.what == "multi-position") {
    calib::SyntheticImuSpec sp;
    sp.seed = a.seed;
    sp.poses = a.poses;
    sp.init_still_s = 50.0;
    sp.acc_truth = calib::acc_model((Eigen::VectorXd(9) << 0.004, -0.009, 0.02, 0.00241, 0.00243, 0.00240, 33120.0, 33270.0, 32360.0).finished());
    sp.gyro_truth = calib::gyro_model((Eigen::VectorXd(9) << 0.006, 0.001, 0.008, -0.05, 0.025, -0.0025, 2.09e-4, 2.10e-4, 2.095e-4).finished(),
                                      Eigen::Vector3d(32777.0, 32460.0, 32512.0));
    const auto sim = calib::simulate_multi_position(sp);
    std::ostringstream oa, og;
    for (std::size_t i = 0; i < sim.t_s.size(); ++i) {
      oa << fmt::format("{:.6f} {:.3f} {:.3f} {:.3f}\n", sim.t_s[i] + 0.01, sim.acc_raw[i](0), sim.acc_raw[i](1), sim.acc_raw[i](2));
      og << fmt::format("{:.6f} {:.3f} {:.3f} {:.3f}\n", sim.t_s[i] + 0.01, sim.gyro_raw[i](0), sim.gyro_raw[i](1), sim.gyro_raw[i](2));
    }
    io::write_file_atomic(a.out + "_acc.mat", oa.str());
    io::write_file_atomic(a.out + "_gyro.mat", og.str());
    io::write_imu_tk_calib(a.out + "_truth_acc.calib", sp.acc_truth);
    io::write_imu_tk_calib(a.out + "_truth_gyro.calib", sp.gyro_truth);
    std::cout << "wrote " << a.out << "_acc.mat, _gyro.mat (" << sim.t_s.size() << " samples, 100 Hz, 50 s still + " << a.poses
              << " poses, seed " << a.seed << ") and the truth as _truth_acc.calib / _truth_gyro.calib\n";
  } else if (a.what == "rate-table") {
    // ADXRS150-like: 2.5 V null, 12.5 mV/(deg/s) (+0.8 % on positive rates), 2 mV/(m/s^2) g-sensitivity,
    // 10-bit ADC noise; table tilts by 10 deg on the last plateaus.
    std::mt19937_64 eng(a.seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    const std::vector<double> rates = {0, 20, 50, 100, 150, -20, -50, -100, -150, 0, 60, -60};
    std::ostringstream os;
    os << "# simulated rate table, seed " << a.seed << "\n# rates_dps: 0,20,50,100,150,-20,-50,-100,-150,0,60,-60\nt_s,gyro_V,f_mps2\n";
    double t = 0.0, prev = 0.0;
    for (std::size_t p = 0; p < rates.size(); ++p) {
      const double f = p >= 9 ? units::kStandardGravity * std::sin(deg_to_rad(10.0)) : 0.0;
      for (int k = 0; k < 1000; ++k, t += 0.01) {
        const double r = k < 200 ? prev + (rates[p] - prev) * k / 200.0 : rates[p];
        const double sf = r >= 0 ? 12.55e-3 : 12.45e-3;
        const double v = 2.5 + sf * r + 2e-3 * (k < 200 ? 0.0 : f) + 0.6e-3 * nd(eng) + (k < 200 ? 0.05 * nd(eng) : 0.0);
        os << fmt::format("{:.2f},{:.6f},{:.4f}\n", t, v, k < 200 ? 0.0 : f);
      }
      prev = rates[p];
    }
    io::write_file_atomic(a.out, os.str());
    std::cout << "wrote " << a.out << " (12 plateaus of 8 s; truth SF+ 12.55, SF- 12.45 mV/(deg/s), g-sens 2 mV/(m/s^2), seed " << a.seed << ")\n";
  } else if (a.what == "thermal") {
    std::mt19937_64 eng(a.seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    const sensor::TemperatureSensor ts;
    std::ostringstream os;
    os << "# simulated temperature sweep 0..50 degC, seed " << a.seed
       << "\n# truth: bias_V = 2.5 + 2e-3 dT - 4e-5 dT^2, dT = T - 298 K\nt_s,temp_V,gyro_V\n";
    for (int i = 0; i < 36000; ++i) {
      const double t = 0.1 * i;
      const double Tk = 273.15 + 50.0 * (0.5 - 0.5 * std::cos(units::kPi * t / 3600.0));
      const double dT = Tk - 298.0;
      const double v = 2.5 + 2e-3 * dT - 4e-5 * dT * dT + 1e-3 * nd(eng);
      const double tv = ts.V_at_ref + ts.scale_V_per_K * (Tk - ts.T_ref_K) + 0.5e-3 * nd(eng);
      os << fmt::format("{:.1f},{:.6f},{:.6f}\n", t, tv, v);
    }
    io::write_file_atomic(a.out, os.str());
    std::cout << "wrote " << a.out << " (1 h sweep 0..50 degC at 10 Hz, seed " << a.seed << ")\n";
  } else {
    throw InputError("<command line>", 0, "what", "simulate multi-position | rate-table | thermal");
  }
}

void add_simulate(CLI::App& parent) {
  auto a = std::make_shared<SimArgs>();
  auto* c = parent.add_subcommand("simulate", "Write a synthetic recording with known truth to try the calibrations on");
  c->add_option("what", a->what, "multi-position | rate-table | thermal")->required();
  c->add_option("--out", a->out, "Output (prefix for multi-position, file otherwise)")->required();
  c->add_option("--seed", a->seed, "Random seed (default 1)");
  c->add_option("--poses", a->poses, "Static poses after the initial interval (multi-position, default 30)");
  c->callback([a] { run_simulate(*a); });
}

const memsnav::cli::Registrar reg{"calib", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("calib", "Calibrations beyond the report: multi-position, tumble, rate table, thermal, apply");
  cmd->require_subcommand(1);
  add_multi_position(*cmd);
  add_tumble(*cmd);
  add_rate_table(*cmd);
  add_thermal(*cmd);
  add_apply(*cmd);
  add_still_bias(*cmd);
  add_simulate(*cmd);
}};

}  // namespace
