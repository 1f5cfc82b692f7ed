#include "memsnav/io/formats/xio.hpp"

#include <algorithm>
#include <array>

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

namespace {
constexpr std::array<const char*, 7> kXioColumns{
    "Time (s)",            "Gyroscope X (deg/s)", "Gyroscope Y (deg/s)", "Gyroscope Z (deg/s)",
    "Accelerometer X (g)", "Accelerometer Y (g)", "Accelerometer Z (g)"};
constexpr std::array<const char*, 3> kMagColumns{"Magnetometer X (uT)", "Magnetometer Y (uT)", "Magnetometer Z (uT)"};

bool has(const std::vector<std::string>& cols, const char* name) {
  return std::find(cols.begin(), cols.end(), name) != cols.end();
}
}  // namespace

bool is_xio_header(const std::vector<std::string>& columns) {
  if (columns.size() < kXioColumns.size()) return false;
  for (std::size_t i = 0; i < kXioColumns.size(); ++i)
    if (columns[i] != kXioColumns[i]) return false;
  return true;
}

ChannelMap xio_channel_map(const std::vector<std::string>& columns) {
  // NGIMU axes to FRD: x as is, y and z negated (180 deg about x; see the header comment).
  std::string text = "t=Time (s)";
  const char* axes[] = {"x", "y", "z"};
  const char* sign[] = {"", "-", "-"};
  for (int i = 0; i < 3; ++i) text += std::string(", acc_") + axes[i] + "=" + sign[i] + kXioColumns[4 + i];
  for (int i = 0; i < 3; ++i) text += std::string(", gyro_") + axes[i] + "=" + sign[i] + kXioColumns[1 + i];
  if (std::all_of(kMagColumns.begin(), kMagColumns.end(), [&](const char* c) { return has(columns, c); }))
    for (int i = 0; i < 3; ++i) text += std::string(", mag_") + axes[i] + "=" + sign[i] + kMagColumns[i];
  return parse_channel_map(text, "xio");
}

std::unique_ptr<Source> open_xio(const std::filesystem::path& path, const SourceOptions& options) {
  std::vector<std::string> cols;
  {
    TableOptions to;
    to.header = true;
    to.skip_lines = options.skip_rows;
    cols = TableReader(path, to).columns();
  }
  if (!is_xio_header(cols)) {
    std::string want;
    for (const char* c : kXioColumns) want += (want.empty() ? "" : ",") + std::string(c);
    throw InputError(path.string(), 1, "", "not an x-io NGIMU CSV: the header must start " + want);
  }
  CsvRecordingOptions co;
  co.table = options;
  co.table.header = true;
  co.table.column_units.clear();
  co.table.channel_map = xio_channel_map(cols);
  if (!options.time_policy && co.table.time.duplicates == TimeAxisOptions::Duplicates::refuse)
    co.table.time.duplicates = TimeAxisOptions::Duplicates::nudge;
  return std::make_unique<CsvRecordingSource>(path, co);
}

}  // namespace memsnav::io
