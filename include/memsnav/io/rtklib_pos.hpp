#pragma once
// RTKLIB solution files (.pos, rnx2rtkp / rtkpost / str2str output) as position fixes.
// Accepted: '%' comment/header lines; the column header line "%  GPST  latitude(deg) longitude(deg)
// height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m) sdun(m) age(s) ratio [vn(m/s) ve(m/s) vu(m/s)
// sdvn sdve sdvu sdvne sdveu sdvun]"; times "YYYY/MM/DD HH:MM:SS.sss" or "WEEK TOW" in GPST (UTC and
// other time systems, and ECEF/ENU solutions, are refused with an InputError naming the header line).
// Times: GPS time as ns since 1970-01-01 00:00:00 in the GPS time scale (RTKLIB's gtime_t: no leap
// seconds), the clock of the RTKLIB .tag files and of the rtk-imu-walk _sf CSV, so fixes and IMU
// frames share one time axis.
// Positions: WGS-84 geodetic -> ECEF -> local NED about an origin (nav/geodesy.hpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "memsnav/nav/navigator.hpp"

namespace memsnav::io {

/// RTKLIB solution quality (the Q column).
enum class RtkQuality : int { fix = 1, float_ = 2, sbas = 3, dgps = 4, single = 5, ppp = 6 };
/// "fix", "float", "sbas", "dgps", "single", "ppp".
const char* rtk_quality_name(int q);

struct RtkPosEpoch {
  std::int64_t t_ns = 0;                              ///< GPST, ns since 1970-01-01 (no leap seconds)
  double lat_deg = 0, lon_deg = 0, height_m = 0;      ///< WGS-84 geodetic, ellipsoidal height
  int q = 0;                                          ///< RtkQuality
  int ns = 0;                                         ///< satellites used
  Eigen::Vector3d sd_neu_m = Eigen::Vector3d::Zero(); ///< sdn, sde, sdu, m (1 sigma)
  double age_s = 0, ratio = 0;                        ///< differential age, s; AR ratio
  std::optional<Eigen::Vector3d> v_neu_mps;           ///< vn, ve, vu, m/s (when the file has them)
  std::optional<Eigen::Vector3d> sd_v_neu_mps;        ///< sdvn, sdve, sdvu, m/s
  std::size_t line = 0;                               ///< 1-based line in the file
};

struct RtkPosFile {
  std::string file;
  std::vector<RtkPosEpoch> epochs;  ///< in file order (times strictly increase)
};

/// Read a .pos file. InputError(file, line, field, ...) on a malformed line: too few fields, a field
/// that is not a number ("latitude(deg)", "Q", "sdn(m)", ...), latitude outside +-90 deg, longitude
/// outside +-180 deg, Q outside 1..6, a negative standard deviation, a bad date/time, a time that does
/// not increase; InputError naming the header line for an unsupported time system or solution type;
/// InputError when the file holds no epoch.
RtkPosFile read_rtklib_pos(const std::filesystem::path& path);

struct PositionFixOptions {
  /// Worst quality kept (1 = fixes only, 2 = fix and float, ... 6 = all).
  int max_q = 2;
  /// Origin of the local NED frame (lat deg, lon deg, height m); nullopt = the first kept epoch.
  std::optional<Eigen::Vector3d> origin_llh;
  /// Heading of the navigation frame's x axis, deg clockwise from north (0: n = NED). Fixes are turned
  /// into that frame (docs/conventions.md: n has x initial forward, z down).
  double nav_heading_deg = 0.0;
  /// Antenna relative to the IMU, body FRD, m (copied into every PositionFix::lever_arm_b).
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();
};

/// A fix with its RTKLIB quality.
struct RtkFix {
  nav::PositionFix fix;  ///< t_ns GPST as above; p_nb_n in m; sigma_m = (sdn, sde, sdu) turned like p
  int q = 0;
  std::optional<Eigen::Vector3d> v_n_mps;  ///< velocity in the same frame (down = -vu), m/s
};

/// Fixes of the epochs with Q <= max_q. origin_out (optional) receives the origin used (lat deg, lon deg,
/// h m). std::invalid_argument when max_q is outside 1..6.
std::vector<RtkFix> position_fixes(const RtkPosFile& pos, const PositionFixOptions& options = {},
                                   Eigen::Vector3d* origin_out = nullptr);

/// GPST seconds since 1970 (RTKLIB gtime_t) of a calendar date and time in GPST; the GPS epoch
/// 1980-01-06 is 315964800 s.
double gpst_seconds(int year, int month, int day, int hour, int minute, double second);
/// GPST seconds since 1970 of a GPS week and time of week, s.
double gpst_seconds_from_week(int week, double tow_s);

}  // namespace memsnav::io
