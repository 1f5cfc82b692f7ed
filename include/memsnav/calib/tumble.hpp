#pragma once
// Six-position / +-1 g tumble calibration for 1-, 2- and 3-axis accelerometers.
//  * per axis, from the outputs with the axis along +g and along -g (report 6.7.3, Tables 11-12):
//      SF = (V(+1g) - V(-1g)) / 2   [output units per g]      B = (V(+1g) + V(-1g)) / 2   [output units]
//  * 3-axis, six (or more) positions with known applied specific force: linear least squares
//      v = M f_g + b   (M 3x3: scale on the diagonal, cross-axis sensitivity off it; f in g; 12 unknowns).
//  * from recordings: static intervals found by detect_static_intervals(), each assigned to a pose by
//    its dominant axis and sign (or the pose the user names per file), with per-pose mean and standard
//    error; the formulas above then run on the pose means (tumble_from_recordings()).
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/calib/static_detect.hpp"

namespace memsnav::calib {

struct TumbleAxis {
  double scale_per_g = 0.0;  ///< output units per g (e.g. V/g); negative when the axis reads inverted
  double bias = 0.0;         ///< output units at 0 g
  /// When a 0 g reading is given: difference between it and the +-1 g midpoint (output units); NaN otherwise.
  double zero_g_mismatch = 0.0;
  /// Standard errors (output units per g / output units) propagated from the pose means' standard
  /// errors; NaN when the readings came without one (tumble_axis()).
  double scale_se = std::numeric_limits<double>::quiet_NaN();
  double bias_se = std::numeric_limits<double>::quiet_NaN();
  double zero_g_mismatch_se = std::numeric_limits<double>::quiet_NaN();
};

/// One axis from its +1 g and -1 g readings (output units). Throws InputError (source) if equal or
/// non-finite. zero_g is optional (NaN = not measured).
TumbleAxis tumble_axis(double v_plus_1g, double v_minus_1g, double v_zero_g = std::numeric_limits<double>::quiet_NaN(),
                       const std::string& source = "<tumble>");

/// 1-, 2- or 3-axis: one TumbleAxis per pair.
std::vector<TumbleAxis> tumble_axes(const std::vector<double>& v_plus_1g, const std::vector<double>& v_minus_1g,
                                    const std::string& source = "<tumble>");

struct SixPositionResult {
  Eigen::Matrix3d M;            ///< output units per g; diagonal = scale, off-diagonal = cross-axis
  Eigen::Vector3d bias;         ///< output units
  Eigen::Vector3d scale_per_g;  ///< diag(M)
  Eigen::Matrix3d cross_axis;   ///< M with rows divided by their diagonal, minus I (dimensionless)
  std::vector<Eigen::Vector3d> residual;  ///< per position, output units
  double rms_residual = 0.0;    ///< output units
  double condition_number = 0.0;
};

/// Fit v_i = M f_i + b from readings v_i (output units) and applied specific force f_i (in g, e.g.
/// (0,0,1) for z along +g). Needs >= 4 positions whose f_i span 3-D (6 = the standard tumble);
/// otherwise InputError saying which orientations to add.
SixPositionResult six_position_fit(const std::vector<Eigen::Vector3d>& readings,
                                   const std::vector<Eigen::Vector3d>& applied_g,
                                   const std::string& source = "<tumble>");

// ------------------------------------------------------------------------------------ from recordings

/// One tumble recording: a single pose per file (pose named or detected) or one continuous recording
/// through all poses. acc holds the measured axes in x, y, z order; unmeasured axes are 0.
struct TumbleRecording {
  std::string name;                   ///< file name, for messages
  std::vector<double> t_s;            ///< s, strictly increasing
  std::vector<Eigen::Vector3d> acc;   ///< output units (counts, V, g ...)
  /// Pose the user states for every static interval of this file: "+x" means the x output is at its
  /// +1 g reading (specific force along +x, i.e. x up for a specific-force sensor), "0" = gravity
  /// along an unmeasured axis (1- and 2-axis units). Empty: detect from the dominant axis and sign.
  std::string pose;
};

struct TumbleOptions {
  int axes = 3;                       ///< measured axes: 1 (x), 2 (x, y) or 3 (x, y, z)
  StaticDetectOptions detect{};       ///< per recording; source_name is set from the recording
  /// Same pose found in more than one static interval (or file): error (default; the message names the
  /// files and time ranges), merge (sample-weighted mean), longest (keep the longest interval) or
  /// aligned (keep the one closest to the axis: largest dominant-axis fraction; hand-held tumbles).
  /// The 0 g pose of a 1-/2-axis unit repeats by nature (every pose with gravity on an unmeasured
  /// axis): with the error policy its intervals are merged, as `calib simulate tumble --axes 1|2` makes.
  enum class Duplicates { error, merge, longest, aligned };
  Duplicates duplicates = Duplicates::error;
  /// An interval is a tumble pose when its dominant axis carries >= cos(max_tilt_deg) of the 1 g
  /// estimate (3 axes: of the interval's own magnitude), a 0 g pose (1-/2-axis) when every measured axis carries <= sin(max_tilt_deg); anything
  /// in between is reported as "tilted" and not used. deg.
  double max_tilt_deg = 25.0;
  /// Prior zero reading and sensitivity for classifying the intervals (output units, output units per
  /// g), 1 or 3 values used per axis; needed for a 1-axis unit with a 0 g pose, otherwise the centre
  /// (median of interval means) and half-range are estimated from the intervals themselves.
  std::optional<Eigen::Vector3d> nominal_bias, nominal_scale_per_g;
  /// Batches for the standard error of an interval mean (batch means: honest when samples are
  /// correlated, e.g. by the RC filter); intervals with fewer than 2 x batches samples use s/sqrt(n).
  std::size_t batches = 10;
  /// Missing poses: false = InputError (default); true = the axes lacking a pose are reported as not
  /// determined (NaN, listed in TumbleResult::undetermined) and the others are still calibrated.
  bool partial = false;
};

/// A static interval with its statistics and its assignment.
struct TumbleInterval {
  std::string source;              ///< recording name
  SampleInterval samples_range;    ///< sample indices in that recording
  double t_begin_s = 0.0, t_end_s = 0.0;  ///< s, recording time of the first / last sample used
  std::size_t samples = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< output units (unmeasured axes 0)
  Eigen::Vector3d stdev = Eigen::Vector3d::Zero(); ///< sample standard deviation, output units
  Eigen::Vector3d sem = Eigen::Vector3d::Zero();   ///< standard error of the mean, output units
  std::string pose;                ///< "+x" ... "-z", "0", or "tilted" (not used)
  std::string detected_pose;       ///< what the dominant-axis rule says (== pose unless the user named it)
  double dominant_fraction = 0.0;  ///< |component on the dominant axis| / 1 g estimate (dimensionless)
  /// Closeness to the pose axis used by Duplicates::aligned: 3 axes, cos of the angle between the
  /// reading and the axis; 1-/2-axis, 1 - | dominant_fraction - 1 | (unmeasured axes unseen).
  double alignment = 0.0;
  bool used = false;               ///< part of a pose used in the fit
  std::vector<std::size_t> merged; ///< for a pose: indices into TumbleResult::intervals it combines
};

struct TumblePoseCheck {
  std::string pose;
  double norm_g = std::numeric_limits<double>::quiet_NaN();  ///< |calibrated measured axes|, g
  /// Angle between the measured vector and the nominal pose axis, deg (for 1-/2-axis a lower bound:
  /// only measured axes are seen). The +-1 g formula reads SF low by about 1 - cos(tilt).
  double tilt_deg = std::numeric_limits<double>::quiet_NaN();
  /// |calibrated| with the tilt-corrected axes (3 axes), g. 1 by construction for the six poses used;
  /// the independent check is TumbleResult::unused_check.
  double norm_g_tilt_corrected = std::numeric_limits<double>::quiet_NaN();
};

/// | |a| - 1 g | over static intervals NOT used by the fit (3 axes): an independent check, g.
struct TumbleNormCheck {
  std::size_t intervals = 0;
  double rms_g = std::numeric_limits<double>::quiet_NaN(), max_g = std::numeric_limits<double>::quiet_NaN();
  double rms_g_tilt_corrected = std::numeric_limits<double>::quiet_NaN();
  double max_g_tilt_corrected = std::numeric_limits<double>::quiet_NaN();
};

struct TumbleResult {
  int axes = 3;
  std::vector<TumbleInterval> intervals;   ///< every static interval found, in input order
  std::vector<TumbleInterval> poses;       ///< one per pose used, in order +x -x +y -y +z -z 0
  std::vector<TumblePoseCheck> checks;     ///< per entry of poses
  std::vector<TumbleAxis> axis;            ///< per measured axis, output units (+-1 g formula)
  /// 3 axes: the same with each pose's on-axis specific force taken as sqrt(1 - off-axis^2) g (the
  /// off-axis components from the other two calibrated axes, iterated to convergence) instead of 1 g:
  /// removes the cos(tilt) error of hand-placed poses, assuming |f| = 1 g (no cross-axis). Empty for 1-/2-axis.
  std::vector<TumbleAxis> axis_tilt_corrected;
  int tilt_iterations = 0;
  TumbleNormCheck unused_check;            ///< 3 axes, when unused static intervals exist
  std::optional<SixPositionResult> six;    ///< 3 axes: six-position fit (cross-axis) on the six poses
  /// Classification centre and 1 g estimate per axis (output units), as used.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), one_g = Eigen::Vector3d::Ones();
  std::vector<std::string> notes;          ///< e.g. a named pose that disagrees with the detected one
  std::vector<std::string> undetermined;   ///< TumbleOptions::partial: "x: pose +x missing", ...
};

/// Static intervals of every recording -> poses -> per-axis bias and scale (+ six-position fit for 3
/// axes). Throws InputError naming the file(s) and time range(s) when a pose is missing, duplicated
/// (Duplicates::error), when no static interval is found, or when the readings do not separate.
TumbleResult tumble_from_recordings(const std::vector<TumbleRecording>& recordings, const TumbleOptions& options);

/// Mean, standard deviation and batch-means standard error of v[iv] (see TumbleOptions::batches).
void interval_stats(const std::vector<Eigen::Vector3d>& v, const SampleInterval& iv, std::size_t batches,
                    Eigen::Vector3d& mean, Eigen::Vector3d& stdev, Eigen::Vector3d& sem);

// ------------------------------------------------------------------------------------------ simulator

/// A continuous tumble recording with known truth: still start, then each pose held for pose_s with
/// hand-held moves (smooth rotation plus handling shake) between them. Output
/// v = M f + b + noise, f the specific force in g (sensor axes), only the first `axes` outputs non-zero.
struct TumbleSimSpec {
  int axes = 3;
  std::vector<std::string> sequence = {"+x", "-x", "+y", "-y", "+z", "-z"};  ///< poses in order ("0": +z for 1-2 axes)
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();  ///< output units per g (cross-axis off-diagonal)
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();   ///< output units
  double rate_hz = 100.0;          ///< Hz
  double init_s = 10.0;            ///< s, still at the start, in the first pose
  double pose_s = 8.0;             ///< s per pose
  double move_s = 3.0;             ///< s per move between poses
  double shake_g = 0.2;            ///< g, std of the handling acceleration during a move
  double noise = 0.002;            ///< output units, white noise std per sample
  double pose_tilt_deg = 0.0;      ///< deg, random tilt of every pose off its axis (hand placement)
  std::uint64_t seed = 1;
};
struct TumbleSim {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> v;                 ///< output units
  std::vector<double> pose_begin_s, pose_end_s;   ///< s, truth of the static parts
};
TumbleSim simulate_tumble(const TumbleSimSpec& spec);

}  // namespace memsnav::calib
