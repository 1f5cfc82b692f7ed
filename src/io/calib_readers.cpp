#include "memsnav/io/calib_readers.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/imu_tk.hpp"

namespace memsnav::io {

namespace {

// Collect the frames of a source into an ImuRecording: channels acc_* / gyro_* / temperature by index.
ImuRecording collect(Source& src, const std::string& name, const std::vector<std::size_t>& acc,
                     const std::vector<std::size_t>& gyro, std::optional<std::size_t> temp) {
  ImuRecording rec;
  rec.name = name;
  Frame f;
  while (src.next(f)) {
    rec.t_s.push_back(ns_to_seconds(f.t_ns));
    rec.acc.emplace_back(f.value[acc[0]], f.value[acc[1]], f.value[acc[2]]);
    if (!gyro.empty()) rec.gyro.emplace_back(f.value[gyro[0]], f.value[gyro[1]], f.value[gyro[2]]);
    if (temp) rec.temp_degC.push_back(f.value[*temp]);
    rec.line.push_back(src.position_line());
  }
  if (rec.t_s.empty()) throw InputError(rec.name, 0, "", "no samples");
  return rec;
}

std::size_t channel(const Source& src, const std::string& name) {
  if (const auto i = src.layout().find(name)) return *i;
  std::string list;
  for (const auto& c : src.layout().channels) list += (list.empty() ? "" : ", ") + c.name;
  throw InputError(src.position().file, 0, name, "no such column (columns: " + list + ")");
}

}  // namespace

void check_increasing(const ImuRecording& rec) {
  TimeAxisCheck check(rec.name, "t_s");
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) check.push_value(rec.t_s[i], 1e9, i < rec.line.size() ? rec.line[i] : 0);
}

ImuRecording read_imu_tk(const std::filesystem::path& acc_path, const std::filesystem::path& gyro_path) {
  ImuTkSource src(acc_path, gyro_path);
  std::string name = acc_path.empty() ? gyro_path.string() : acc_path.string();
  if (!acc_path.empty() && !gyro_path.empty()) name += " + " + gyro_path.string();
  if (acc_path.empty()) {
    // Gyro only: ImuRecording keeps the gyro triad in `gyro`; `acc` is required by its users.
    ImuRecording rec = collect(src, name, {0, 1, 2}, {}, std::nullopt);
    rec.gyro = std::move(rec.acc);
    rec.acc.clear();
    return rec;
  }
  return collect(src, name, {0, 1, 2}, gyro_path.empty() ? std::vector<std::size_t>{} : std::vector<std::size_t>{3, 4, 5},
                 std::nullopt);
}

ImuRecording read_imu_csv(const std::filesystem::path& path, const std::string& t_col,
                          const std::vector<std::string>& acc_cols, const std::vector<std::string>& gyro_cols,
                          const std::string& temp_col) {
  if (acc_cols.size() != 3) throw InputError(path.string(), 0, "", "need exactly 3 accelerometer columns");
  if (!gyro_cols.empty() && gyro_cols.size() != 3) throw InputError(path.string(), 0, "", "need 0 or 3 gyro columns");
  CsvRecordingOptions o;
  o.table.time_column = t_col;
  o.table.check_profile = false;
  CsvRecordingSource src(path, o);
  std::vector<std::size_t> ia, ig;
  for (const auto& c : acc_cols) ia.push_back(channel(src, c));
  for (const auto& c : gyro_cols) ig.push_back(channel(src, c));
  std::optional<std::size_t> it;
  if (!temp_col.empty()) it = channel(src, temp_col);
  return collect(src, path.string(), ia, ig, it);
}

ImuRecording read_mpu6050(const std::filesystem::path& path) {
  SourceOptions o;
  o.check_profile = false;
  auto src = open_mpu6050(path, o);
  return collect(*src, path.string(), {0, 1, 2}, {3, 4, 5}, 6);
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
