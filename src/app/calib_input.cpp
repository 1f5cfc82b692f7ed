#include "memsnav/app/calib_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/table_reader.hpp"
#include "memsnav/sensor/adc.hpp"

namespace memsnav::app {

std::string resolve_imu_format(const std::string& format, const std::string& file) {
  if (format != "auto") return format;
  if (std::filesystem::path(file).extension() == ".mat") return "imu_tk";
  io::TableReader r(file);
  return r.column_index("acc_x_g") ? "mpu6050" : "csv";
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

ChannelRecording read_channel_recording(const std::string& path, const sensor::TestBedConfig& tb,
                                        const std::string& legacy_channel) {
  io::TableReader r(path);
  ChannelRecording rec;
  rec.file = r.file();
  const auto& cols = r.columns();
  std::optional<std::size_t> t_col;
  std::vector<std::size_t> src_col;
  if (!r.has_header()) {
    if (cols.size() != 1)
      throw InputError(rec.file, 0, "", "no header line: only a legacy file with one number per line is accepted "
                                        "(the project's CSV starts with 't_s,<channel>_<unit>,...')");
    rec.layout.channels.push_back({legacy_channel, unit_from_channel_name(legacy_channel).value_or(Unit::counts)});
    src_col.push_back(0);
  } else {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == "t_s") {
        t_col = i;
        continue;
      }
      const auto u = unit_from_channel_name(cols[i]);
      if (!u) throw InputError(rec.file, 1, cols[i], "column name has no unit suffix (_counts, _V, _mV, ...)");
      if (rec.layout.size() >= kMaxChannels) throw InputError(rec.file, 1, cols[i], "more than 16 channels");
      rec.layout.channels.push_back({cols[i], *u});
      src_col.push_back(i);
    }
    if (!t_col) throw InputError(rec.file, 1, "t_s", "missing time column t_s");
  }
  const auto sensor_of = [&](const std::string& ch) -> const sensor::AnalogSensorProfile* {
    if (ch.rfind("acc_", 0) == 0) return &tb.accelerometer;
    if (ch.rfind("gyro_", 0) == 0 && ch.find("temp") == std::string::npos) return &tb.gyroscope;
    return nullptr;
  };
  std::vector<double> row;
  std::size_t n = 0;
  while (r.next(row)) {
    Frame f;
    if (t_col) {
      f.t_ns = seconds_to_ns(row[*t_col]);
      if (!rec.frames.empty() && f.t_ns <= rec.frames.back().t_ns)
        throw InputError(rec.file, r.line_number(), "t_s",
                         f.t_ns == rec.frames.back().t_ns ? "duplicated timestamp" : "timestamp goes backwards");
    } else {
      f.t_ns = static_cast<std::int64_t>(n) * seconds_to_ns(tb.sample_interval_s);
    }
    for (std::size_t c = 0; c < src_col.size(); ++c) {
      const double v = row[src_col[c]];
      const auto& info = rec.layout.channels[c];
      if (info.unit == Unit::counts) {
        const auto chk = sensor::check_counts(tb.adc, v, sensor_of(info.name));
        if (chk.status != sensor::CountStatus::ok)
          throw InputError(rec.file, r.line_number(), info.name,
                           fmt::format("{} ({:.10g}; {}-bit ADC: 0..{})", sensor::describe(chk.status), v, tb.adc.bits,
                                       tb.adc.max_count()));
        if (chk.saturated()) f.saturated |= 1U << c;
      }
      f.value[c] = v;
    }
    rec.frames.push_back(f);
    ++n;
  }
  if (rec.frames.empty()) throw InputError(rec.file, 0, "", "recording has no samples");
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

std::string axis_of(const std::string& channel) {
  const auto us = channel.rfind('_');
  return us == std::string::npos ? channel : channel.substr(0, us);
}

}  // namespace memsnav::app
