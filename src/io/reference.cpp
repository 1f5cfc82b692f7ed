#include "memsnav/io/reference.hpp"

#include <cmath>
#include <cstdio>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/formats/pyshoe_mat.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

ReferenceTrack reference_from_pyshoe(const std::filesystem::path& path) {
  const PyShoeTrial t = read_pyshoe_mat(path, false);
  if (t.gt_m.empty()) throw InputError(t.file, 0, "gt", "no variable 'gt' (the VICON positions)");
  ReferenceTrack r;
  r.file = t.file;
  r.frame = "VICON frame (z up; not heading-aligned)";
  TimeAxisCheck check(t.file, "ts");
  for (std::size_t i = 0; i < t.ts_s.size(); ++i) r.t_ns.push_back(check.push_value(t.ts_s[i], 1e9, i + 1));
  r.p_m = t.gt_m;
  for (const auto& [name, v] : t.trial_error_m) r.published_errors_m.emplace_back("trial_error_" + name, v);
  if (t.best_error_m) r.published_errors_m.emplace_back("best_error", *t.best_error_m);
  return r;
}

ReferenceTrack reference_from_rtklib_pos(const std::filesystem::path& path, const PositionFixOptions& options) {
  const RtkPosFile pos = read_rtklib_pos(path);
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const auto fixes = position_fixes(pos, options, &origin);
  if (fixes.empty())
    throw InputError(pos.file, 0, "Q", "no epoch with quality " + std::to_string(options.max_q) + " (" +
                                           rtk_quality_name(options.max_q) + ") or better");
  ReferenceTrack r;
  r.file = pos.file;
  char b[160];
  std::snprintf(b, sizeof b, "local NED about lat %.8f deg, lon %.8f deg, h %.3f m (WGS-84)%s", origin[0], origin[1],
                origin[2], options.nav_heading_deg != 0.0 ? ", turned to the navigation heading" : "");
  r.frame = b;
  for (const auto& f : fixes) {
    r.t_ns.push_back(f.fix.t_ns);
    r.p_m.push_back(f.fix.p_nb_n);
    r.sigma_m.push_back(f.fix.sigma_m);
  }
  return r;
}

ReferenceTrack reference_from_trajectory_csv(const std::filesystem::path& path) {
  TableReader tr(path);
  const std::size_t ct = tr.require_column("t_s"), cx = tr.require_column("x_m"), cy = tr.require_column("y_m"),
                    cz = tr.require_column("z_m");
  const auto cyaw = tr.column_index("yaw_deg");
  ReferenceTrack r;
  r.file = tr.file();
  r.frame = "navigation frame (x initial forward, z down)";
  TimeAxisCheck check(r.file, "t_s");
  std::vector<double> row;
  while (tr.next(row)) {
    r.t_ns.push_back(check.push_value(row[ct], 1e9, tr.line_number()));
    r.p_m.emplace_back(row[cx], row[cy], row[cz]);
    if (cyaw) r.yaw_deg.push_back(row[*cyaw]);
  }
  if (r.t_ns.empty()) throw InputError(r.file, 0, "", "no rows");
  return r;
}

ReferenceTrack read_reference_track(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".mat" || ext == ".MAT") return reference_from_pyshoe(path);
  if (ext == ".pos") {
    PositionFixOptions o;
    o.max_q = 1;
    return reference_from_rtklib_pos(path, o);
  }
  return reference_from_trajectory_csv(path);
}

}  // namespace memsnav::io
