#pragma once
// Navigation configuration as YAML (memsnav navigate --config FILE; format in docs/navigation.md):
// every key carries its unit in its name (gravity_mps2, align_s, zupt_sigma_mps), sections follow
// nav::NavConfig (front_end, noise, detector, aiding, pdr). The Kalibr imu.yaml that
// `memsnav allan --imu-yaml` writes is accepted as is: its four noise keys (accelerometer_noise_density,
// accelerometer_random_walk, gyroscope_noise_density, gyroscope_random_walk, Kalibr's units) at the top
// level or under noise:, and its rostopic / update_rate keys (ignored: the densities are continuous-time,
// independent of the rate). Files are applied on top of a base, so several merge in order.
//
// A table's column map may live in the same file (channel_map:, io/channel_map.hpp), so a user's own
// logger is described once.
//
// Every defect raises InputError(file, line, key, message): a YAML syntax error, an unknown key (the
// message lists the section's keys), a known quantity with another unit ("gravity_g": the message names
// gravity_mps2), a key without its unit ("window" for window_samples), a value with a unit in it
// ("9.8 m/s^2"), a value out of range.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/io/channel_map.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::io {

/// Apply the YAML file at `path` on top of `base`. Throws InputError (see the file comment).
/// A top-level `channel_map:` (the column/unit/axis mapping of a table, YAML form of io/channel_map.hpp)
/// is stored into *channel_map; with channel_map null such a file is refused (it would be ignored).
nav::NavConfig load_nav_config(const std::filesystem::path& path, const nav::NavConfig& base = {},
                               std::optional<ChannelMap>* channel_map = nullptr);

/// The same from text; `source_name` names it in errors.
nav::NavConfig parse_nav_config(const std::string& yaml_text, const std::string& source_name,
                                const nav::NavConfig& base = {}, std::optional<ChannelMap>* channel_map = nullptr);

/// The configuration as YAML that parse_nav_config reads back to the same values (numbers in shortest
/// round-trip form), each key with its unit and meaning in a comment.
std::string format_nav_config(const nav::NavConfig& config);

/// A --config argument: an existing path as is; else a bundled configuration by name
/// ("foot-mounted" -> data_path("data/nav/foot-mounted.yaml")). Throws InputError naming the argument
/// and the bundled names when neither exists.
std::filesystem::path resolve_nav_config(const std::string& path_or_name);

/// Names of the bundled configurations (stems of data/nav/*.yaml), sorted.
std::vector<std::string> bundled_nav_configs();

/// Every key the loader accepts, "section.key" (top-level keys without a section), in file order.
std::vector<std::string> nav_config_keys();

}  // namespace memsnav::io
