#include "memsnav/io/rtklib_pos.hpp"

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/line_reader.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/nav/geodesy.hpp"

namespace memsnav::io {

namespace {

// Days from 1970-01-01 of a proleptic Gregorian date (H. Hinnant's civil-from-days inverse).
std::int64_t days_from_civil(int y, int m, int d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153U * static_cast<unsigned>(m + (m > 2 ? -3 : 9)) + 2U) / 5U + static_cast<unsigned>(d) - 1U;
  const unsigned doe = yoe * 365U + yoe / 4U - yoe / 100U + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

constexpr std::int64_t kGpsEpochS = 315964800;  // 1980-01-06 00:00:00 in seconds since 1970

void tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t s = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
}

// Columns after the time (the names used as InputError fields, as RTKLIB writes them).
constexpr const char* kCols[] = {"latitude(deg)", "longitude(deg)", "height(m)", "Q",    "ns",     "sdn(m)",
                                 "sde(m)",        "sdu(m)",         "sdne(m)",   "sdeu(m)", "sdun(m)", "age(s)",
                                 "ratio",         "vn(m/s)",        "ve(m/s)",   "vu(m/s)", "sdvn",    "sdve",
                                 "sdvu"};

// "YYYY/MM/DD" "HH:MM:SS.sss" -> ns since 1970 (GPST scale).
std::int64_t calendar_ns(std::string_view date, std::string_view time, const std::string& file, std::size_t line) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double s = 0;
  const std::string ds(date), ts(time);
  char extra = 0;
  if (std::sscanf(ds.c_str(), "%d/%d/%d%c", &y, &mo, &d, &extra) != 3 || mo < 1 || mo > 12 || d < 1 || d > 31)
    throw InputError(file, line, "GPST", "bad date '" + ds + "' (expected YYYY/MM/DD)");
  if (std::sscanf(ts.c_str(), "%d:%d:%lf%c", &h, &mi, &s, &extra) != 3 || h < 0 || h > 23 || mi < 0 || mi > 59 ||
      !(s >= 0.0 && s < 61.0))
    throw InputError(file, line, "GPST", "bad time '" + ts + "' (expected HH:MM:SS.sss)");
  // GPS time starts in 1980; nanoseconds since 1970 in int64 reach 2262. Outside that, a corrupt line.
  if (y < 1980 || y > 2200) throw InputError(file, line, "GPST", "year " + std::to_string(y) + " outside 1980..2200");
  const std::int64_t whole = days_from_civil(y, mo, d) * 86400 + h * 3600 + mi * 60;
  return whole * 1'000'000'000 + std::llround(s * 1e9);
}

void check_header(std::string_view line, const std::string& file, std::size_t n) {
  if (line.find("latitude(deg)") == std::string_view::npos) {
    for (const char* bad : {"x-ecef", "e-baseline", "n-baseline"})
      if (line.find(bad) != std::string_view::npos)
        throw InputError(file, n, "", std::string("solution in ") + bad + " form: only latitude/longitude/height is read");
    return;
  }
  std::vector<std::string_view> t;
  tokens(line.substr(1), t);
  if (t.empty() || t[0] != "GPST")
    throw InputError(file, n, "GPST", "time system '" + std::string(t.empty() ? "" : t[0]) +
                                          "' is not supported (write GPST times: rnx2rtkp -t without -u)");
}

RtkPosEpoch parse_epoch(const std::vector<std::string_view>& t, const std::string& file, std::size_t n) {
  RtkPosEpoch e;
  e.line = n;
  std::size_t k = 2;
  if (t[0].find('/') != std::string_view::npos) {
    e.t_ns = calendar_ns(t[0], t[1], file, n);
  } else {
    const long long week = parse_integer(t[0], file, n, "GPST");
    const double tow = parse_double(t[1], file, n, "GPST");
    if (week < 0 || week > 11000 || !(tow >= 0.0 && tow < 604800.0))  // week 11000: year 2190
      throw InputError(file, n, "GPST", "bad GPS week/time of week");
    e.t_ns = (kGpsEpochS + week * 604800) * 1'000'000'000LL + std::llround(tow * 1e9);
  }
  const std::size_t have = t.size() - k;
  if (have < 13)
    throw InputError(file, n, kCols[have], "line ends after " + std::to_string(have) + " fields of the 13 (to ratio)");
  double v[19] = {};
  for (std::size_t i = 0; i < 19 && i < have; ++i) v[i] = parse_double(t[k + i], file, n, kCols[i]);
  e.lat_deg = v[0];
  e.lon_deg = v[1];
  e.height_m = v[2];
  if (!(std::fabs(e.lat_deg) <= 90.0)) throw InputError(file, n, kCols[0], "latitude outside -90..90 deg");
  if (!(std::fabs(e.lon_deg) <= 180.0)) throw InputError(file, n, kCols[1], "longitude outside -180..180 deg");
  if (v[3] != std::floor(v[3]) || v[3] < 1 || v[3] > 6) throw InputError(file, n, "Q", "quality must be 1..6");
  e.q = static_cast<int>(v[3]);
  if (v[4] != std::floor(v[4]) || v[4] < 0 || v[4] > 1000) throw InputError(file, n, "ns", "satellite count must be 0..1000");
  e.ns = static_cast<int>(v[4]);
  e.sd_neu_m = Eigen::Vector3d(v[5], v[6], v[7]);
  for (int i = 0; i < 3; ++i)
    if (!(e.sd_neu_m[i] >= 0.0)) throw InputError(file, n, kCols[5 + i], "standard deviation must be >= 0");
  e.age_s = v[11];
  e.ratio = v[12];
  if (have >= 19) {
    e.v_neu_mps = Eigen::Vector3d(v[13], v[14], v[15]);
    e.sd_v_neu_mps = Eigen::Vector3d(v[16], v[17], v[18]);
  }
  return e;
}

}  // namespace

const char* rtk_quality_name(int q) {
  switch (q) {
    case 1: return "fix";
    case 2: return "float";
    case 3: return "sbas";
    case 4: return "dgps";
    case 5: return "single";
    case 6: return "ppp";
    default: return "unknown";
  }
}

double gpst_seconds(int year, int month, int day, int hour, int minute, double second) {
  return static_cast<double>(days_from_civil(year, month, day) * 86400 + hour * 3600 + minute * 60) + second;
}

double gpst_seconds_from_week(int week, double tow_s) {
  return static_cast<double>(kGpsEpochS + static_cast<std::int64_t>(week) * 604800) + tow_s;
}

RtkPosFile read_rtklib_pos(const std::filesystem::path& path) {
  RtkPosFile out;
  out.file = path.string();
  LineReader r(path);
  std::string_view line;
  std::vector<std::string_view> t;
  while (r.next(line)) {
    const std::string_view s = trim(line);
    const std::size_t n = r.line_number();
    if (s.empty()) continue;
    if (s.front() == '%') {
      check_header(s, out.file, n);
      continue;
    }
    tokens(s, t);
    if (t.size() < 2) throw InputError(out.file, n, "GPST", "no time (expected YYYY/MM/DD HH:MM:SS.sss or WEEK TOW)");
    RtkPosEpoch e = parse_epoch(t, out.file, n);
    if (!out.epochs.empty() && e.t_ns <= out.epochs.back().t_ns)
      throw InputError(out.file, n, "GPST",
                       "time does not increase (line " + std::to_string(out.epochs.back().line) + " is later or equal)");
    out.epochs.push_back(e);
  }
  if (out.epochs.empty()) throw InputError(out.file, 0, "", "no solution epochs (an RTKLIB .pos file?)");
  return out;
}

std::vector<RtkFix> position_fixes(const RtkPosFile& pos, const PositionFixOptions& o, Eigen::Vector3d* origin_out) {
  if (o.max_q < 1 || o.max_q > 6) throw std::invalid_argument("position_fixes: max_q must be 1..6");
  std::vector<RtkFix> out;
  std::optional<nav::LocalNed> frame;
  if (o.origin_llh)
    frame.emplace(units::deg_to_rad((*o.origin_llh)[0]), units::deg_to_rad((*o.origin_llh)[1]), (*o.origin_llh)[2]);
  const double psi = units::deg_to_rad(o.nav_heading_deg);
  Eigen::Matrix3d R_n_ned = Eigen::Matrix3d::Identity();  // NED -> n: turn by -heading about down
  R_n_ned(0, 0) = std::cos(psi);
  R_n_ned(0, 1) = std::sin(psi);
  R_n_ned(1, 0) = -std::sin(psi);
  R_n_ned(1, 1) = std::cos(psi);
  for (const auto& e : pos.epochs) {
    if (e.q > o.max_q) continue;
    const double lat = units::deg_to_rad(e.lat_deg), lon = units::deg_to_rad(e.lon_deg);
    if (!frame) frame.emplace(lat, lon, e.height_m);
    RtkFix f;
    f.q = e.q;
    f.fix.t_ns = e.t_ns;
    f.fix.p_nb_n = R_n_ned * frame->ned(lat, lon, e.height_m);
    // Per-axis sigmas turned with the frame: exact at 0/90 deg; otherwise the horizontal pair is mixed
    // in quadrature (the covariance's diagonal with the NE correlation ignored).
    const double c = std::cos(psi), s = std::sin(psi);
    const double sn = e.sd_neu_m[0], se = e.sd_neu_m[1];
    f.fix.sigma_m = Eigen::Vector3d(std::sqrt(c * c * sn * sn + s * s * se * se),
                                    std::sqrt(s * s * sn * sn + c * c * se * se), e.sd_neu_m[2]);
    f.fix.lever_arm_b = o.lever_arm_b;
    if (e.v_neu_mps) f.v_n_mps = R_n_ned * Eigen::Vector3d((*e.v_neu_mps)[0], (*e.v_neu_mps)[1], -(*e.v_neu_mps)[2]);
    if (e.sd_v_neu_mps) {
      const double vn = (*e.sd_v_neu_mps)[0], ve = (*e.sd_v_neu_mps)[1];
      f.sd_v_n_mps = Eigen::Vector3d(std::sqrt(c * c * vn * vn + s * s * ve * ve),
                                     std::sqrt(s * s * vn * vn + c * c * ve * ve), (*e.sd_v_neu_mps)[2]);
    }
    out.push_back(f);
  }
  if (origin_out && frame)
    *origin_out = Eigen::Vector3d(units::rad_to_deg(frame->lat0_rad()), units::rad_to_deg(frame->lon0_rad()),
                                  frame->height0_m());
  return out;
}

}  // namespace memsnav::io
