#include "memsnav/io/calib_report.hpp"

#include <cmath>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/plot.hpp"

namespace memsnav::io {

namespace {
nlohmann::json vec(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(std::isfinite(v(i)) ? nlohmann::json(v(i)) : nlohmann::json());
  return j;
}
nlohmann::json mat(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) j.push_back(vec(m.row(i).transpose()));
  return j;
}
}  // namespace

std::string plot_text(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') o += '\\';
    o += c;
  }
  return o;
}

namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
}  // namespace

nlohmann::json to_json(const calib::TriadModel& m) {
  return {{"T", mat(m.T)}, {"K", vec(m.K)}, {"b_counts", vec(m.b)}};
}

nlohmann::json to_json(const calib::FitDiagnostics& d) {
  return {{"singular_values", vec(d.singular_values)}, {"condition_number", num(d.condition_number)},
          {"rank", d.rank},
          {"sigma", num(d.sigma)},
          {"param_std", vec(d.param_std)}};
}

nlohmann::json multi_position_json(const calib::MultiPositionResult& r, const calib::MultiPositionOptions& o) {
  nlohmann::json j;
  j["gravity_mps2"] = o.gravity_mps2;
  j["detection"] = {{"init_interval_s", o.detect.init_interval_s},
                    {"window_s", o.detect.window_s},
                    {"threshold_multiplier", o.detect.threshold_multiplier},
                    {"threshold_counts2", r.detection.threshold},
                    {"init_measure_counts2", r.detection.init_measure},
                    {"sample_period_s", r.detection.sample_period_s},
                    {"static_poses", r.detection.intervals.size()}};
  const auto& a = r.acc;
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : a.poses)
    poses.push_back({{"t_begin_s", p.t_begin_s},
                     {"t_end_s", p.t_end_s},
                     {"samples", p.interval.size()},
                     {"raw_mean_counts", vec(p.raw_mean)},
                     {"norm_before_mps2", p.norm_before_mps2},
                     {"norm_after_mps2", p.norm_after_mps2}});
  auto stats = [](const calib::NormStats& s) {
    return nlohmann::json{{"mean_abs_mps2", s.mean_abs}, {"rms_mps2", s.rms}, {"max_abs_mps2", s.max_abs}};
  };
  j["accelerometer"] = {
      {"model", "a = T K (raw - b); T upper-triangular unit-diagonal, param order a_yz a_zy a_zx Kx Ky Kz bx by bz"},
      {"initial", to_json(a.initial)},
      {"fitted", to_json(a.model)},
      {"gravity_norm_residual_before", stats(a.before)},
      {"gravity_norm_residual_after", stats(a.after)},
      {"coverage",
       {{"eigenvalues", vec(a.coverage.eigenvalues)},
        {"ratio_min_max", a.coverage.ratio},
        {"poses_axis_positive", {a.coverage.positive_per_axis(0), a.coverage.positive_per_axis(1), a.coverage.positive_per_axis(2)}},
        {"poses_axis_negative", {a.coverage.negative_per_axis(0), a.coverage.negative_per_axis(1), a.coverage.negative_per_axis(2)}}}},
      {"diagnostics", to_json(a.diagnostics)},
      {"iterations", a.iterations},
      {"converged", a.converged},
      {"poses", poses}};
  if (r.has_gyro) {
    const auto& g = r.gyro;
    nlohmann::json tr = nlohmann::json::array();
    for (std::size_t i = 0; i < g.residual_after_rad.size(); ++i)
      tr.push_back({{"rotation_deg", units::rad_to_deg(g.rotation_angle_rad[i])},
                    {"residual_before_deg", units::rad_to_deg(g.residual_before_rad[i])},
                    {"residual_after_deg", units::rad_to_deg(g.residual_after_rad[i])}});
    j["gyroscope"] = {
        {"model", "w = T K (raw - b); b from the initial still interval; param order g_yz g_zy g_xz g_zx g_xy g_yx Kx Ky Kz"},
        {"initial", to_json(g.initial)},
        {"fitted", to_json(g.model)},
        {"gravity_direction_residual_rms_before_deg", units::rad_to_deg(g.rms_before_rad)},
        {"gravity_direction_residual_rms_after_deg", units::rad_to_deg(g.rms_after_rad)},
        {"diagnostics", to_json(g.diagnostics)},
        {"iterations", g.iterations},
        {"converged", g.converged},
        {"transitions", tr}};
  }
  return j;
}

std::vector<std::filesystem::path> multi_position_plots(const std::filesystem::path& dir,
                                                        const calib::MultiPositionResult& r,
                                                        const std::vector<double>& t_s, double g,
                                                        const std::string& subtitle_raw) {
  std::filesystem::create_directories(dir);
  const std::string subtitle = plot_text(subtitle_raw);
  std::vector<std::filesystem::path> out;
  const auto& a = r.acc;
  {
    PlotSeries before{"before (initial guess)", {}, {}, "linespoints", {}, {}, "pt 7 ps 1.2"};
    PlotSeries after{"after fit", {}, {}, "linespoints", {}, {}, "pt 7 ps 1.2 lc rgb '#cc0000'"};
    for (std::size_t i = 0; i < a.poses.size(); ++i) {
      before.x.push_back(static_cast<double>(i));
      before.y.push_back(a.poses[i].norm_before_mps2 - g);
      after.x.push_back(static_cast<double>(i));
      after.y.push_back(units::mps2_to_mg(a.poses[i].norm_after_mps2 - g));
    }
    PlotSpec p1{"Gravity-norm error per static pose, before calibration", subtitle, "static pose index",
                "|a| - g (m/s^2)", false, false, false, "top right", {before}};
    PlotSpec p2{"after calibration (RMS " + std::to_string(units::mps2_to_mg(a.after.rms)).substr(0, 5) + " mg = " +
                    std::to_string(a.after.rms).substr(0, 7) + " m/s^2)", subtitle,
                "static pose index", "|a| - g (mg)", false, false, false, "top right", {after}};
    const auto f = dir / "mp_pose_norms.png";
    write_plot_grid(f, {p1, p2}, 2, 1, 1100, 900);
    out.push_back(f);
  }
  {
    std::vector<PlotSpec> panels;
    for (int hemi = 0; hemi < 2; ++hemi) {
      PlotSeries circle{"unit circle", {}, {}, "lines", {}, {}, "lc rgb '#888888'"};
      for (int k = 0; k <= 100; ++k) {
        circle.x.push_back(std::cos(2.0 * units::kPi * k / 100.0));
        circle.y.push_back(std::sin(2.0 * units::kPi * k / 100.0));
      }
      PlotSeries pts{hemi == 0 ? "poses with u_z >= 0" : "poses with u_z < 0", {}, {}, "points", {}, {},
                     "pt 7 ps 1.5 lc rgb '#0060c0'"};
      for (const auto& p : a.poses) {
        const Eigen::Vector3d u = a.model.apply(p.raw_mean).normalized();
        if ((u.z() >= 0.0) == (hemi == 0)) {
          pts.x.push_back(u.x());
          pts.y.push_back(u.y());
        }
      }
      PlotSpec s{hemi == 0 ? "Gravity directions in sensor frame, +z hemisphere" : "-z hemisphere",
                 subtitle + "; coverage eigenvalue ratio " + std::to_string(a.coverage.ratio).substr(0, 5) + ", " +
                     std::to_string(a.poses.size()) + " poses", "u_x (gravity direction, x)", "u_y",
                 false, false, true, "bottom right", {circle, pts}};
      panels.push_back(s);
    }
    const auto f = dir / "mp_coverage.png";
    write_plot_grid(f, panels, 1, 2, 1400, 700);
    out.push_back(f);
  }
  {
    PlotSeries m{"window variance measure", {}, {}, "lines", {}, {}, ""};
    const std::size_t step = std::max<std::size_t>(1, t_s.size() / 5000);
    for (std::size_t i = 0; i < t_s.size(); i += step) {
      m.x.push_back(t_s[i]);
      m.y.push_back(std::max(r.detection.variance_measure[i], 1e-12));
    }
    PlotSeries thr{"threshold", {t_s.front(), t_s.back()}, {r.detection.threshold, r.detection.threshold}, "lines",
                   {}, {}, "lw 2 lc rgb '#cc0000'"};
    PlotSeries st{"static intervals", {}, {}, "lines", {}, {}, "lw 4 lc rgb '#00a000'"};
    for (const auto& iv : r.detection.intervals) {
      st.x.insert(st.x.end(), {t_s[iv.begin], t_s[iv.begin], t_s[iv.end - 1], t_s[iv.end - 1]});
      const double lo = r.detection.threshold * 0.01, hi = r.detection.threshold * 0.3;
      st.y.insert(st.y.end(), {lo, hi, hi, lo});
    }
    PlotSpec s{"Static-interval detection (" + std::to_string(r.detection.intervals.size()) + " intervals)",
               subtitle, "time (s)", "sqrt(sum var_axis^2) (raw units^2)", false, true, false, "top right",
               {m, thr, st}};
    const auto f = dir / "mp_static_detection.png";
    write_plot(f, s, 1400, 600);
    out.push_back(f);
  }
  if (r.has_gyro) {
    PlotSeries b{"before (bias only, nominal scale)", {}, {}, "linespoints", {}, {}, "pt 7"};
    PlotSeries af{"after fit", {}, {}, "linespoints", {}, {}, "pt 7 lc rgb '#cc0000'"};
    for (std::size_t i = 0; i < r.gyro.residual_after_rad.size(); ++i) {
      b.x.push_back(static_cast<double>(i));
      b.y.push_back(std::max(units::rad_to_deg(r.gyro.residual_before_rad[i]), 1e-4));
      af.x.push_back(static_cast<double>(i));
      af.y.push_back(std::max(units::rad_to_deg(r.gyro.residual_after_rad[i]), 1e-4));
    }
    PlotSpec s{"Gyro: angle between integrated and measured gravity direction per rotation", subtitle,
               "rotation index (between static poses)", "direction error (deg)", false, true, false, "top right",
               {b, af}};
    const auto f = dir / "mp_gyro_residual.png";
    write_plot(f, s, 1100, 600);
    out.push_back(f);
  }
  return out;
}

CalibrationRecord multi_position_record(const calib::MultiPositionResult& r, const std::string& serial,
                                        const std::string& profile, std::vector<SourceRecording> sources) {
  CalibrationRecord rec;
  rec.sensor_serial = serial;
  rec.profile = profile;
  rec.method = "multi-position";
  rec.sources = std::move(sources);
  const char* ax[3] = {"x", "y", "z"};
  const auto& a = r.acc.model;
  for (int k = 0; k < 3; ++k) rec.parameters.emplace_back(std::string("acc_bias_") + ax[k] + "_counts", a.b(k));
  for (int k = 0; k < 3; ++k)
    rec.parameters.emplace_back(std::string("acc_scale_") + ax[k] + "_mps2_per_count", a.K(k));
  const Eigen::VectorXd pa = calib::acc_params(a);
  rec.parameters.emplace_back("acc_misalign_yz_rad", pa(0));
  rec.parameters.emplace_back("acc_misalign_zy_rad", pa(1));
  rec.parameters.emplace_back("acc_misalign_zx_rad", pa(2));
  rec.parameters.emplace_back("acc_norm_residual_rms_mps2", r.acc.after.rms);
  rec.parameters.emplace_back("acc_static_poses", static_cast<double>(r.acc.poses.size()));
  rec.matrices["acc_T"] = a.T;
  rec.matrices["acc_K"] = a.K;
  rec.matrices["acc_b"] = a.b;
  if (r.has_gyro) {
    const auto& g = r.gyro.model;
    for (int k = 0; k < 3; ++k) rec.parameters.emplace_back(std::string("gyro_bias_") + ax[k] + "_counts", g.b(k));
    for (int k = 0; k < 3; ++k)
      rec.parameters.emplace_back(std::string("gyro_scale_") + ax[k] + "_radps_per_count", g.K(k));
    const Eigen::VectorXd pg = calib::gyro_params(g);
    const char* nm[6] = {"yz", "zy", "xz", "zx", "xy", "yx"};
    for (int k = 0; k < 6; ++k) rec.parameters.emplace_back(std::string("gyro_misalign_") + nm[k] + "_rad", pg(k));
    rec.parameters.emplace_back("gyro_direction_residual_rms_rad", r.gyro.rms_after_rad);
    rec.matrices["gyro_T"] = g.T;
    rec.matrices["gyro_K"] = g.K;
    rec.matrices["gyro_b"] = g.b;
  }
  rec.notes.push_back("model: y = T K (raw - b) (imu_tk convention); accelerometer in m/s^2, gyro in rad/s");
  return rec;
}

calib::TriadModel triad_from_record(const CalibrationRecord& rec, const std::string& p, const std::string& where) {
  auto get = [&](const std::string& name, Eigen::Index rows, Eigen::Index cols) {
    const auto it = rec.matrices.find(name);
    if (it == rec.matrices.end())
      throw InputError(where, 0, "matrices." + name, "calibration has no '" + name + "' matrix (method " + rec.method + ")");
    if (it->second.rows() != rows || it->second.cols() != cols)
      throw InputError(where, 0, "matrices." + name, "wrong shape");
    return it->second;
  };
  calib::TriadModel m;
  m.T = get(p + "_T", 3, 3);
  m.K = get(p + "_K", 3, 1);
  m.b = get(p + "_b", 3, 1);
  return m;
}

}  // namespace memsnav::io
