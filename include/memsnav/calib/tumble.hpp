#pragma once
// Six-position / +-1 g tumble calibration for 1-, 2- and 3-axis accelerometers.
//  * per axis, from the outputs with the axis along +g and along -g (report 6.7.3, Tables 11-12):
//      SF = (V(+1g) - V(-1g)) / 2   [output units per g]      B = (V(+1g) + V(-1g)) / 2   [output units]
//  * 3-axis, six (or more) positions with known applied specific force: linear least squares
//      v = M f_g + b   (M 3x3: scale on the diagonal, cross-axis sensitivity off it; f in g; 12 unknowns).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace memsnav::calib {

struct TumbleAxis {
  double scale_per_g = 0.0;  ///< output units per g (e.g. V/g); negative when the axis reads inverted
  double bias = 0.0;         ///< output units at 0 g
  /// When a 0 g reading is given: difference between it and the +-1 g midpoint (output units); NaN otherwise.
  double zero_g_mismatch = 0.0;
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

}  // namespace memsnav::calib
