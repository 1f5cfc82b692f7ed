#pragma once
// The "pyshoe" format: the PyShoe / University of Toronto foot-mounted dataset's processed MATLAB v5
// files (../shared/data/pyshoe-vicon/SOURCE.txt), read with Debian's libmatio. Variables used:
//   imu  N x 6  acc x, y, z (m/s^2), gyro x, y, z (rad/s), sensor axes
//   ts   1 x N  sample times, s (200 Hz)
//   gt   N x 3  VICON foot position per sample, m, VICON frame (not heading-aligned)   [reference]
//   trial_error 1 x 5, best_detector, best_error: the publisher's per-trial 2-D ARMSE   [reference]
//   zv_shoe_opt 1 x N  the publisher's stance labels (int64 0/1)                        [reference]
// Spec "pyshoe:FILE.mat"; a bare path ending in .mat whose file is MATLAB v5 with imu and ts is
// detected. Channels acc_x_mps2 .. acc_z_mps2, gyro_x_radps .. gyro_z_radps in body FRD.
//
// Frame conversion at the io boundary: the sensor's convention is read from the data. The trials start
// at rest, so the mean specific force over the first 0.5 s lies along one axis with |f| about g; FRD at
// rest reads f = (0, 0, -g). That axis is brought to z by a cyclic permutation (a rotation), and when it
// reads +g (pointing up, 2 of the 28 trials here) the result is turned 180 deg about x (y, z negated).
// The gyro gets the same rotation. RecordingInfo::extra "frame" says what was done.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

/// A signed axis permutation (a proper rotation here): out[i] = sign[i] * in[axis[i]].
struct AxisTransform {
  std::array<int, 3> axis{0, 1, 2};
  std::array<double, 3> sign{1.0, 1.0, 1.0};
  Eigen::Vector3d apply(const Eigen::Vector3d& v) const {
    return {sign[0] * v[axis[0]], sign[1] * v[axis[1]], sign[2] * v[axis[2]]};
  }
  bool identity() const { return axis == std::array<int, 3>{0, 1, 2} && sign == std::array<double, 3>{1, 1, 1}; }
  /// "x, -y, -z": each FRD axis in sensor axes.
  std::string text() const;
};

/// The rotation taking a sensor's axes to FRD from its mean specific force at rest f_rest (m/s^2,
/// sensor axes): the largest component becomes z (cyclic permutation), then y and z are negated when it
/// was positive, so FRD reads (.., .., -|f_z|). nullopt when |f_rest| is not within 0.5 g .. 1.5 g
/// (not at rest: no convention can be read).
std::optional<AxisTransform> frd_from_rest(const Eigen::Vector3d& f_rest);

/// One trial as stored (sensor axes), read whole (files are about 1 MB).
struct PyShoeTrial {
  std::string file;
  std::vector<double> ts_s;                    ///< ts, s
  std::vector<std::array<double, 6>> imu;      ///< acc m/s^2, gyro rad/s, sensor axes
  std::vector<Eigen::Vector3d> gt_m;           ///< VICON positions, m (empty when the file has no gt)
  /// trial_error as (name, m): shoe, ared, ared_dup, mbgtd, vicon (empty when absent).
  std::vector<std::pair<std::string, double>> trial_error_m;
  /// zv_shoe_opt: the publisher's stance labels per sample (SHOE at its per-trial optimal threshold),
  /// true = still; empty when absent.                                                     [reference]
  std::vector<bool> zv_shoe_opt;
  std::string best_detector;                   ///< "" when absent
  std::optional<double> best_error_m;
};

/// Read a PyShoe .mat. with_imu false: only ts, gt and the reference errors (a reference track).
/// InputError(file, 0, variable, ...) when the file is not MATLAB v5 or is corrupt/truncated, when a
/// variable is missing ("no variable 'imu'", listing those present), of the wrong class or shape, or
/// holds a non-finite value (the message names the row), and when ts, imu and gt differ in length.
PyShoeTrial read_pyshoe_mat(const std::filesystem::path& path, bool with_imu = true);
/// True when the file is a MATLAB v5/7.3 file holding variables imu and ts (bare-path detection).
bool looks_like_pyshoe_mat(const std::filesystem::path& path);

class PyShoeMatSource : public Source {
 public:
  /// Reads the file (read_pyshoe_mat), checks ts through TimeAxisCheck (options.time) and finds the
  /// frame conversion (InputError field "imu" when the trial does not start at rest).
  explicit PyShoeMatSource(const std::filesystem::path& path, const SourceOptions& options = {});
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override;
  /// line: the 1-based sample (row of imu) of the last frame.
  SourcePosition position() const override { return SourcePosition{trial_.file, i_}; }
  std::size_t position_line() const override { return i_; }
  const TimeAxisCheck* time_axis() const override { return &time_; }
  /// The rotation applied (sensor -> FRD).
  const AxisTransform& frame() const { return frd_; }
  /// The trial as read (sensor axes), for the reference and the detector labels.
  const PyShoeTrial& trial() const { return trial_; }

 private:
  PyShoeTrial trial_;
  AxisTransform frd_;
  Layout layout_;
  RecordingInfo info_;
  TimeAxisCheck time_;
  std::vector<std::int64_t> t_ns_;
  std::size_t i_ = 0;
};

}  // namespace memsnav::io
