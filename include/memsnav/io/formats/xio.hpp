#pragma once
// The "xio" format: the x-io NGIMU sensors CSV (x-io Gait-Tracking short_walk.csv; NGIMU GUI exports):
// header "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),
// Accelerometer Y (g),Accelerometer Z (g)", optionally "Magnetometer X (uT)" .. Z and more columns (not
// read). Spec "xio:FILE"; a bare path whose header starts like that is detected.
// It is the csv reader with a built-in channel map (io/channel_map.hpp): channels acc_*_g, gyro_*_dps,
// mag_*_uT in body FRD. The NGIMU reads +1 g on its z axis when level at rest (z up; short_walk.csv
// starts still, not level, at about (-0.49, 0.24, 0.84) g): FRD = (x, -y, -z) of the sensor, a turn of
// 180 deg about x, for every triad.
// Time: the NGIMU repeats timestamps (205 zero steps in short_walk.csv, each next to a double step):
// under the default policy (TimeAxisOptions::Duplicates::refuse) this format nudges them instead
// (Duplicates::nudge: 1 us after the previous time, counted in stats().duplicate_times); keep stays keep,
// and a policy asked for (SourceOptions::time_policy, --time-policy) is applied as asked.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "memsnav/core/source.hpp"
#include "memsnav/io/channel_map.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

/// True when a header is the NGIMU layout: "Time (s)", then the three gyroscope and the three
/// accelerometer columns (bare-path auto-detection).
bool is_xio_header(const std::vector<std::string>& columns);
/// The FRD channel map of an NGIMU header (time, gyro, acc, and the magnetometer when present).
ChannelMap xio_channel_map(const std::vector<std::string>& columns);
/// "xio:FILE": InputError(file, 1, "", ...) when the header is not the NGIMU layout.
std::unique_ptr<Source> open_xio(const std::filesystem::path& path, const SourceOptions& options);

}  // namespace memsnav::io
