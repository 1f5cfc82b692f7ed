#include "memsnav/app/calib_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <system_error>

#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/channels.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/sensor/adc.hpp"

namespace memsnav::app {

std::string resolve_imu_format(const std::string& format, const std::string& file) {
  if (format != "auto") return format;
  if (std::filesystem::path(file).extension() == ".mat") return "imu_tk";
  return is_mpu6050_file(file) ? "mpu6050" : "csv";
}

bool is_source_spec(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return true;
  if (std::filesystem::exists(path, ec)) return false;
  const auto colon = path.find(':');
  if (colon == std::string::npos) return false;
  const auto schemes = io::source_schemes();
  return std::find(schemes.begin(), schemes.end(), path.substr(0, colon)) != schemes.end();
}

bool is_mpu6050_file(const std::string& file) {
  io::SourceOptions o;
  o.adc_bits = 0;
  o.check_profile = false;
  o.table_rate_hz = 1.0;  // a table without a time column is still a table (not an MPU6050 file)
  return io::open_source("csv:" + file, o)->layout().find("acc_x_g").has_value();
}

io::ImuRecording read_imu(const ImuInput& in) {
  const std::string f = resolve_imu_format(in.format, in.file);
  if (f == "imu_tk") return io::read_imu_tk(in.file, in.gyro_file);
  if (f == "mpu6050") return io::read_mpu6050(in.file);
  if (f == "csv") {
    if (in.acc_cols.empty()) throw RequestError("acc_cols", "required for format csv");
    return io::read_imu_csv(in.file, in.t_col, in.acc_cols, in.gyro_cols, "");
  }
  throw RequestError("format", "unknown format '" + f + "' (imu_tk, mpu6050, csv)");
}

io::ChannelData read_table_channels(const std::string& file, const std::vector<std::string>& channels,
                                    const std::string& time_column, std::optional<double> rate_hz) {
  io::SourceOptions o;
  o.adc_bits = 0;  // counts are checked by the job against its test bed (or not at all)
  o.check_profile = false;
  o.time_column = time_column;
  o.table_rate_hz = rate_hz;
  io::ChannelSelection sel;
  sel.channels = channels;
  return io::read_channels("csv:" + file, sel, o);
}

namespace {

// A table without a header: its columns are c0, c1, ... (io::TableReader), all unitless.
bool headerless(const Layout& lay) {
  for (std::size_t i = 0; i < lay.size(); ++i)
    if (lay.channels[i].name != "c" + std::to_string(i) || lay.channels[i].unit != Unit::unitless) return false;
  return true;
}

}  // namespace

ChannelRecording read_channel_recording(const std::string& path, const sensor::TestBedConfig& tb,
                                        const std::string& legacy_channel) {
  // Through the one reading path: a table with a time column (t_s, ...) or, without one (a legacy file,
  // one number per line), timed by the test bed's sample interval.
  // A folder (legacy:DIR) or a scheme spec (sim:SCENARIO) opens as such.
  io::SourceOptions o;
  const bool spec = is_source_spec(path);
  o.adc_bits = spec ? tb.adc.bits : 0;  // tables: counts are checked below against the ADC and sensors
  o.testbed = tb.name;
  o.table_rate_hz = 1.0 / tb.sample_interval_s;
  io::ChannelData d = io::read_channels(spec ? path : "csv:" + path, {}, o);
  ChannelRecording rec;
  rec.file = d.file;
  for (const auto& c : d.channels) rec.layout.channels.push_back({c.name, c.file_unit});
  if (headerless(rec.layout)) {
    if (rec.layout.size() != 1)
      throw InputError(rec.file, 0, "", "no header line: only a legacy file with one number per line is accepted "
                                        "(the project's CSV starts with 't_s,<channel>_<unit>,...')");
    // A legacy file names no channel: the request does.
    rec.layout.channels[0] = {legacy_channel, unit_from_channel_name(legacy_channel).value_or(Unit::counts)};
  }
  // Saturation is a calibration policy: at the ADC rails and at the sensor's output swing (profile).
  const auto sensor_of = [&](const std::string& ch) -> const sensor::AnalogSensorProfile* {
    if (ch.rfind("acc_", 0) == 0) return &tb.accelerometer;
    if (ch.rfind("gyro_", 0) == 0 && ch.find("temp") == std::string::npos) return &tb.gyroscope;
    return nullptr;
  };
  const std::size_t rows = d.data.rows();
  rec.frames.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    Frame& f = rec.frames[i];
    f.t_ns = d.data.t_ns[i];
    f.seq = i;
    for (std::size_t c = 0; c < rec.layout.size(); ++c) {
      const double v = d.data.values[c][i];
      const auto& info = rec.layout.channels[c];
      if (info.unit == Unit::counts) {
        const auto chk = sensor::check_counts(tb.adc, v, sensor_of(info.name));
        if (chk.status != sensor::CountStatus::ok)
          throw InputError(rec.file, d.data.line[i], info.name,
                           fmt::format("{} ({:.10g}; {}-bit ADC: 0..{})", sensor::describe(chk.status), v, tb.adc.bits,
                                       tb.adc.max_count()));
        if (chk.saturated()) f.saturated |= 1U << c;
      }
      f.value[c] = v;
    }
  }
  return rec;
}

calib::ChannelBias channel_mean(const ChannelRecording& rec, const std::string& channel, int points,
                                const sensor::AdcConfig& adc) {
  if (!rec.layout.find(channel)) {
    std::string avail;
    for (const auto& c : rec.layout.channels) avail += (avail.empty() ? "" : ", ") + c.name;
    throw InputError(rec.file, 1, channel, "no such channel (available: " + avail + ")");
  }
  const std::size_t n = points > 0 ? static_cast<std::size_t>(points) : rec.frames.size();
  if (n > rec.frames.size())
    throw InputError(rec.file, 0, channel, fmt::format("needs {} samples, recording has {}", n, rec.frames.size()));
  auto b = calib::average_channel(rec.frames, rec.layout, channel, {0, n}, adc);
  if (std::isnan(b.mean_V)) throw InputError(rec.file, 1, channel, "channel is not a voltage (_counts, _V or _mV)");
  return b;
}

double mean_supply_V(const ChannelRecording& rec, int points) {
  const auto idx = rec.layout.find("supply_V");
  if (!idx) return sensor::kNaN;
  const std::size_t n =
      points > 0 ? std::min<std::size_t>(static_cast<std::size_t>(points), rec.frames.size()) : rec.frames.size();
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = rec.frames[i].value[*idx];
    if (!(v > 0.0)) throw InputError(rec.file, 0, "supply_V", "supply voltage must be > 0");
    sum += v;
  }
  return sum / static_cast<double>(n);
}

Eigen::Vector3d mpu6050_gyro_scale() {
  const double k = *nav::to_si(Unit::dps, 1.0);
  return {-k, k, k};
}

Eigen::Vector3d per_axis(const std::vector<double>& v, const char* field) {
  if (v.size() == 1) return Eigen::Vector3d::Constant(v[0]);
  if (v.size() == 3) return {v[0], v[1], v[2]};
  throw RequestError(field, "give 1 or 3 values");
}

std::string axis_of(const std::string& channel) {
  const auto us = channel.rfind('_');
  return us == std::string::npos ? channel : channel.substr(0, us);
}

}  // namespace memsnav::app
