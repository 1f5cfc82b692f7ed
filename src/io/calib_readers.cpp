#include "memsnav/io/calib_readers.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

namespace {

void read_triad_file(const std::filesystem::path& p, std::vector<double>& t, std::vector<Eigen::Vector3d>& v,
                     std::vector<std::size_t>& lines) {
  TableOptions o;
  o.header = false;
  TableReader r(p, o);
  if (r.columns().size() != 4)
    throw InputError(r.file(), 0, "", "imu_tk file must have 4 columns (t, x, y, z), found " +
                                          std::to_string(r.columns().size()));
  std::vector<double> row;
  while (r.next(row)) {
    t.push_back(row[0]);
    v.emplace_back(row[1], row[2], row[3]);
    lines.push_back(r.line_number());
  }
}

}  // namespace

void check_increasing(const ImuRecording& rec) {
  for (std::size_t i = 1; i < rec.t_s.size(); ++i)
    if (!(rec.t_s[i] > rec.t_s[i - 1]))
      throw InputError(rec.name, i < rec.line.size() ? rec.line[i] : 0, "t_s",
                       "timestamp not increasing (" + std::to_string(rec.t_s[i]) + " s after " +
                           std::to_string(rec.t_s[i - 1]) + " s)");
}

ImuRecording read_imu_tk(const std::filesystem::path& acc_path, const std::filesystem::path& gyro_path) {
  ImuRecording rec;
  rec.name = acc_path.string();
  if (!acc_path.empty()) read_triad_file(acc_path, rec.t_s, rec.acc, rec.line);
  if (!gyro_path.empty()) {
    std::vector<double> tg;
    std::vector<std::size_t> lg;
    read_triad_file(gyro_path, tg, rec.gyro, lg);
    if (acc_path.empty()) {
      rec.t_s = tg;
      rec.line = lg;
      rec.name = gyro_path.string();
    } else {
      if (tg.size() != rec.t_s.size())
        throw InputError(gyro_path.string(), 0, "", "gyro file has " + std::to_string(tg.size()) +
                                                        " rows, accelerometer file " + std::to_string(rec.t_s.size()));
      for (std::size_t i = 0; i < tg.size(); ++i)
        if (std::abs(tg[i] - rec.t_s[i]) > 1e-6)
          throw InputError(gyro_path.string(), lg[i], "c0", "timestamp differs from the accelerometer file's");
      rec.name += " + " + gyro_path.string();
    }
  }
  if (rec.t_s.empty()) throw InputError(rec.name, 0, "", "no samples");
  check_increasing(rec);
  return rec;
}

ImuRecording read_imu_csv(const std::filesystem::path& path, const std::string& t_col,
                          const std::vector<std::string>& acc_cols, const std::vector<std::string>& gyro_cols,
                          const std::string& temp_col) {
  TableReader r(path);
  ImuRecording rec;
  rec.name = path.string();
  if (acc_cols.size() != 3) throw InputError(rec.name, 0, "", "need exactly 3 accelerometer columns");
  if (!gyro_cols.empty() && gyro_cols.size() != 3) throw InputError(rec.name, 0, "", "need 0 or 3 gyro columns");
  const std::size_t it = r.require_column(t_col);
  std::array<std::size_t, 3> ia{}, ig{};
  for (std::size_t k = 0; k < 3; ++k) ia[k] = r.require_column(acc_cols[k]);
  for (std::size_t k = 0; k < gyro_cols.size(); ++k) ig[k] = r.require_column(gyro_cols[k]);
  std::optional<std::size_t> iT;
  if (!temp_col.empty()) iT = r.require_column(temp_col);
  std::vector<double> row;
  while (r.next(row)) {
    rec.t_s.push_back(row[it]);
    rec.acc.emplace_back(row[ia[0]], row[ia[1]], row[ia[2]]);
    if (!gyro_cols.empty()) rec.gyro.emplace_back(row[ig[0]], row[ig[1]], row[ig[2]]);
    if (iT) rec.temp_degC.push_back(row[*iT]);
    rec.line.push_back(r.line_number());
  }
  if (rec.t_s.empty()) throw InputError(rec.name, 0, "", "no samples");
  check_increasing(rec);
  return rec;
}

ImuRecording read_mpu6050(const std::filesystem::path& path) {
  return read_imu_csv(path, "sec", {"acc_x_g", "acc_y_g", "acc_z_g"}, {"gyro_x_dps", "gyro_y_dps", "gyro_z_dps"},
                      "temp_C");
}

void make_uniform_time(ImuRecording& rec) {
  const std::size_t n = rec.t_s.size();
  if (n < 2) return;
  const double t0 = rec.t_s.front();
  const double dt = (rec.t_s.back() - t0) / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) rec.t_s[i] = t0 + static_cast<double>(i) * dt;
}

calib::TriadModel read_imu_tk_calib(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "", "cannot open calibration file");
  std::vector<double> v;
  std::string line;
  std::size_t ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ls(line);
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
        throw InputError(path.string(), ln, "", "not a finite number: '" + tok + "'");
      v.push_back(x);
    }
  }
  if (v.size() != 21)
    throw InputError(path.string(), 0, "", "expected 21 numbers (T 3x3, K 3x3, b 3), found " + std::to_string(v.size()));
  calib::TriadModel m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      m.T(r, c) = v[static_cast<std::size_t>(3 * r + c)];
      const double k = v[static_cast<std::size_t>(9 + 3 * r + c)];
      if (r == c) m.K(r) = k;
      else if (k != 0.0) throw InputError(path.string(), 0, "K", "scale matrix must be diagonal");
    }
  for (int r = 0; r < 3; ++r) m.b(r) = v[static_cast<std::size_t>(18 + r)];
  return m;
}

void write_imu_tk_calib(const std::filesystem::path& path, const calib::TriadModel& m) {
  std::ostringstream os;
  os << std::setprecision(9);
  for (int r = 0; r < 3; ++r) os << m.T(r, 0) << " " << m.T(r, 1) << " " << m.T(r, 2) << "\n";
  os << "\n";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) os << (r == c ? m.K(r) : 0.0) << (c == 2 ? "\n" : " ");
  os << "\n" << m.b(0) << "\n" << m.b(1) << "\n" << m.b(2) << "\n";
  write_file_atomic(path, os.str());
}

}  // namespace memsnav::io
