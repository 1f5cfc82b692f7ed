#pragma once
// Sensor profiles and test-bed configurations as YAML data files (profiles/*.yaml, format in
// docs/profiles.md). Datasheet units with unit suffixes in the file (sensitivity_mV_per_g, ...);
// conversion to SI happens once, here. Every defect (unknown key, missing required key, wrong type,
// impossible value) raises memsnav::InputError naming the file, the line and the key path.
#include <filesystem>
#include <string>
#include <vector>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::io {

/// Folder searched for bare profile names: $MEMSNAV_PROFILE_DIR when set and non-empty, else
/// io::data_path("profiles") (see data_dir.hpp).
std::filesystem::path profile_dir();

/// Resolve a profile argument: an existing path (or anything containing '/' or ending in .yaml/.yml)
/// is used as is; a bare name "adxl203" becomes profile_dir()/"adxl203.yaml". Throws InputError when
/// the file does not exist.
std::filesystem::path resolve_profile_path(const std::string& path_or_name);

/// Load one analog sensor profile (`type: accelerometer|gyroscope`), converted to SI.
sensor::AnalogSensorProfile load_profile(const std::string& path_or_name);

/// Load a test-bed configuration (`type: testbed`); its sensors are referenced by profile name
/// (resolved like load_profile, relative paths against the test-bed file's folder first).
sensor::TestBedConfig load_testbed(const std::string& path_or_name);

/// Parse a sensor profile from YAML text (for tests and embedded use); `source_name` names it in errors.
sensor::AnalogSensorProfile parse_profile(const std::string& yaml_text, const std::string& source_name);

/// Bare names (file stems) of all *.yaml files in profile_dir(), sorted.
std::vector<std::string> list_profiles();

/// What a profile file is, from its `type:` key: "accelerometer", "gyroscope" or "testbed".
std::string profile_type(const std::string& path_or_name);

}  // namespace memsnav::io
