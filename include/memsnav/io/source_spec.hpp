#pragma once
// The option-carrying source specs parsed without opening anything: "sim:", "iio:", "i2c:", "serial:",
// "imu_tk:". open_source opens these schemes from parse_source_spec's result (the one place their
// specs are parsed) and only then touches a device or a file, so a spec is refused the same way
// whether or not the device exists. format_source_spec writes a parsed spec back as text that parses
// to the same spec (the fuzz target source_spec checks both).
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "memsnav/io/ads1x15.hpp"
#include "memsnav/io/formats/serial.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/iio_source.hpp"

namespace memsnav::io {

/// "imu_tk:ACC[,GYRO]": either path may be empty, not both.
struct ImuTkSpec {
  std::filesystem::path acc, gyro;
  bool operator==(const ImuTkSpec&) const = default;
};

using SourceSpec = std::variant<SimSpec, IioSourceSpec, I2cSourceSpec, SerialSpec, ImuTkSpec>;

/// The schemes parse_source_spec covers ("sim", "iio", "i2c", "serial", "imu_tk").
std::vector<std::string> spec_source_schemes();

/// Parse a spec of one of the schemes above; nullopt for any other spec (a file path, "csv:...").
/// InputError(spec, 0, key, message) for a bad one; nothing is opened or read.
std::optional<SourceSpec> parse_source_spec(const std::string& spec);

/// The spec as text ("sim:stationary,errors=report,..."): every field written, so that
/// parse_source_spec(format_source_spec(s)) == s for every s parse_source_spec returned.
std::string format_source_spec(const SourceSpec& spec);

}  // namespace memsnav::io
