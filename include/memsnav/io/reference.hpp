#pragma once
// Reference tracks ("known answers") for evaluation: positions per time from
//   a PyShoe .mat            gt (VICON foot position per IMU sample), with the publisher's per-trial
//                            2-D ARMSE (trial_error, best_error) in published_errors_m
//   an RTKLIB .pos           the RTK solutions (fixes only by default) in local NED about the first
//   a trajectory CSV         t_s,x_m,y_m,z_m[,yaw_deg] (TrajectoryCsvWriter's layout, navigation frame)
// read_reference_track picks the reader from the file: .mat -> PyShoe, .pos -> RTKLIB, else CSV.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "memsnav/io/rtklib_pos.hpp"

namespace memsnav::io {

struct ReferenceTrack {
  std::string file;
  /// What the positions are in, for reports: "VICON frame (z up; not heading-aligned)", "local NED
  /// about lat .. lon .. h ..", "navigation frame (x initial forward, z down)".
  std::string frame;
  std::vector<std::int64_t> t_ns;       ///< sample times, ns (the clock of the matching IMU data)
  std::vector<Eigen::Vector3d> p_m;     ///< positions, m, in `frame`
  std::vector<double> yaw_deg;          ///< heading, deg (trajectory CSV with yaw_deg; else empty)
  std::vector<Eigen::Vector3d> sigma_m; ///< 1-sigma per axis, m (.pos; else empty)
  /// Errors the data's publisher reports for its own method, m ("trial_error_shoe", "best_error", ...).
  std::vector<std::pair<std::string, double>> published_errors_m;
  std::size_t size() const { return t_ns.size(); }
};

/// gt of a PyShoe .mat (times from ts). InputError as read_pyshoe_mat, and field "gt" when absent.
ReferenceTrack reference_from_pyshoe(const std::filesystem::path& path);
/// Fixes of an RTKLIB .pos (PositionFixOptions: quality, origin, heading). InputError as
/// read_rtklib_pos, or when no epoch has the quality asked for.
ReferenceTrack reference_from_rtklib_pos(const std::filesystem::path& path, const PositionFixOptions& options = {});
/// A trajectory CSV: columns t_s, x_m, y_m, z_m required (InputError naming the missing one), yaw_deg
/// optional; times strictly increasing.
ReferenceTrack reference_from_trajectory_csv(const std::filesystem::path& path);
/// By extension (.mat, .pos, else CSV). For .pos, options.max_q defaults to fixes only here.
ReferenceTrack read_reference_track(const std::filesystem::path& path);

}  // namespace memsnav::io
