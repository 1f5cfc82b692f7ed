#include "memsnav/io/formats/imu_tk.hpp"

#include <cmath>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace {
void open_triad(std::optional<TableReader>& r, const std::filesystem::path& p) {
  TableOptions o;
  o.header = false;
  r.emplace(p, o);
  if (r->columns().size() != 4)
    throw InputError(r->file(), 0, "", "imu_tk file must have 4 columns (t, x, y, z), found " +
                                           std::to_string(r->columns().size()));
}
}  // namespace

std::pair<std::filesystem::path, std::filesystem::path> parse_imu_tk_spec(const std::string& rest) {
  const auto comma = rest.find(',');
  std::string acc = std::string(trim(rest.substr(0, comma)));
  std::string gyro = comma == std::string::npos ? std::string() : std::string(trim(rest.substr(comma + 1)));
  if (acc.empty() && gyro.empty())
    throw InputError("imu_tk:" + rest, 0, "", "no file (imu_tk:ACC.mat,GYRO.mat, imu_tk:ACC.mat or imu_tk:,GYRO.mat)");
  return {acc, gyro};
}

ImuTkSource::ImuTkSource(const std::filesystem::path& acc, const std::filesystem::path& gyro,
                         const SourceOptions& options)
    : time_(acc.empty() ? gyro.string() : acc.string(), "t_s", options.time), bits_(options.table_adc_bits) {
  if (acc.empty() && gyro.empty()) throw InputError("imu_tk:", 0, "", "no file");
  if (!acc.empty()) {
    open_triad(acc_, acc);
    for (const char* n : {"acc_x_counts", "acc_y_counts", "acc_z_counts"}) layout_.channels.push_back({n, Unit::counts});
  }
  if (!gyro.empty()) {
    open_triad(gyro_, gyro);
    for (const char* n : {"gyro_x_counts", "gyro_y_counts", "gyro_z_counts"})
      layout_.channels.push_back({n, Unit::counts});
  }
  first_file_ = acc_ ? acc_->file() : gyro_->file();
  info_.file = first_file_;
  info_.device = "replay:imu_tk:" + (acc_ ? acc_->file() : std::string()) + (gyro_ ? "," + gyro_->file() : std::string());
  info_.time_source = "column 1 (s)";
}

bool ImuTkSource::next(Frame& out) {
  const bool a = acc_ && acc_->next(ra_);
  const bool g = gyro_ && gyro_->next(rg_);
  if (acc_ && gyro_ && a != g) {
    const auto& shorter = a ? *gyro_ : *acc_;
    throw InputError(shorter.file(), 0, "",
                     "ends after " + std::to_string(stats_.frames) + " rows, the other file of the pair has more");
  }
  if (!a && !g) {
    time_.finish();
    if (stats_.frames == 0) throw InputError(first_file_, 0, "", "no samples");
    return false;
  }
  out = Frame{};
  std::size_t c = 0;
  double t = 0.0;
  if (a) {
    t = ra_[0];
    line_ = acc_->line_number();
    for (std::size_t k = 1; k < 4; ++k) out.value[c++] = ra_[k];
  }
  if (g) {
    if (a && std::abs(rg_[0] - ra_[0]) > 1e-6)
      throw InputError(gyro_->file(), gyro_->line_number(), "c0", "timestamp differs from the accelerometer file's");
    if (!a) {
      t = rg_[0];
      line_ = gyro_->line_number();
    }
    for (std::size_t k = 1; k < 4; ++k) out.value[c++] = rg_[k];
  }
  if (bits_) check_counts(out, c, a);
  out.t_ns = time_.push_value(t, 1e9, line_);
  stamp(out);
  return true;
}

// The same rule as the csv source for tables: counts are range-checked only against an ADC the caller
// names (imu_tk's own counts are 16-bit and otherwise only read as numbers).
void ImuTkSource::check_counts(Frame& f, std::size_t n, bool acc_row) const {
  const double max_count = static_cast<double>((1LL << *bits_) - 1);
  for (std::size_t c = 0; c < n; ++c) {
    const double v = f.value[c];
    if (v < 0.0 || v > max_count || v != std::floor(v)) {
      const bool from_acc = acc_row && c < 3;
      const auto& r = from_acc ? *acc_ : *gyro_;
      std::ostringstream text;
      text << "count " << v << " outside 0.." << static_cast<long long>(max_count) << " (" << *bits_ << "-bit ADC)";
      throw InputError(r.file(), r.line_number(), "c" + std::to_string(from_acc ? c + 1 : c % 3 + 1), text.str());
    }
    if (v == 0.0 || v == max_count) f.saturated |= 1U << c;
  }
}

SourcePosition ImuTkSource::position() const { return SourcePosition{first_file_, line_}; }

}  // namespace memsnav::io
