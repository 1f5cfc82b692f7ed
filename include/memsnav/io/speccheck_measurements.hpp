#pragma once
// spec-check input and output adapters: the measurements YAML (already-measured voltages, e.g. the
// 2007 report's Tables 9-14 in data/report-2007/spec-measurements.yaml; format in docs/spec-check.md),
// the text table and the JSON document.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/speccheck/speccheck.hpp"

namespace memsnav::io {

struct SpecMeasurementsFile {
  speccheck::SpecMeasurements measurements;
  std::string accelerometer_profile;  ///< profile name/path named in the file ("" when absent)
  std::string gyroscope_profile;
  std::string file;
};

/// Parse a measurements YAML file. Unknown keys, missing fields, non-numbers and impossible values
/// raise InputError naming the file, line and key.
SpecMeasurementsFile load_spec_measurements(const std::filesystem::path& path);
/// Same from text (tests); source_name names it in errors.
SpecMeasurementsFile parse_spec_measurements(const std::string& yaml_text, const std::string& source_name);

/// Fixed-width table, one line per check, then a summary line.
std::string format_spec_table(const std::vector<speccheck::CheckLine>& lines);
/// {"lines":[...], "summary":{pass,fail,info}, "all_pass":bool}; NaN written as null.
nlohmann::json spec_to_json(const std::vector<speccheck::CheckLine>& lines);

}  // namespace memsnav::io
