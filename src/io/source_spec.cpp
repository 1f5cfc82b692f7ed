#include "memsnav/io/source_spec.hpp"

#include <fmt/core.h>

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/imu_tk.hpp"

namespace memsnav::io {

namespace {

// Shortest text that parses back to the same double.
std::string spec_number(double v) { return fmt::format("{}", v); }

std::string join_plus(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : "+") + i;
  return s;
}

struct SpecWriter {
  std::string operator()(const SimSpec& s) const {
    std::string t = "sim:" + s.scenario + ",errors=" + s.errors;
    if (!s.enable.empty()) t += ",enable=" + s.enable;
    if (!s.disable.empty()) t += ",disable=" + s.disable;
    if (s.testbed) t += ",testbed=" + *s.testbed;
    if (s.preroll_s) t += ",preroll_s=" + spec_number(*s.preroll_s);
    if (s.duration_s) t += ",duration_s=" + spec_number(*s.duration_s);
    return t + ",unit=" + std::to_string(s.unit);
  }
  std::string operator()(const IioSourceSpec& s) const {
    std::string t = "iio:" + s.device;
    if (!s.channels.empty()) {
      t += ",channels=";
      for (std::size_t i = 0; i < s.channels.size(); ++i)
        t += (i ? "+" : "") + s.channels[i].name + ":" + s.channels[i].channel;
    }
    if (s.rate_hz) t += ",rate=" + spec_number(*s.rate_hz);
    if (!s.root.empty()) t += ",root=" + s.root;
    if (!s.uri.empty()) t += ",uri=" + s.uri;
    if (!s.trigger.empty()) t += ",trigger=" + s.trigger;
    if (!s.mode.empty()) t += ",mode=" + s.mode;
    if (s.buffer) t += ",buffer=" + std::to_string(s.buffer);
    return t;
  }
  std::string operator()(const I2cSourceSpec& s) const {
    return "i2c:" + s.bus + ":" + fmt::format("0x{:02x}", s.address) +
           ",chip=" + (s.model == Ads1x15Model::ads1115 ? "ads1115" : "ads1015") + ",channels=" + join_plus(s.channels) +
           ",rate=" + spec_number(s.rate_hz) + ",fsr=" + spec_number(s.fsr_v) + ",units=" + (s.counts ? "counts" : "V");
  }
  std::string operator()(const SerialSpec& s) const {
    std::string t = "serial:" + s.port + ",baud=" + std::to_string(s.baud) +
                    ",timeout_ms=" + std::to_string(s.timeout.count()) + ",reconnect_s=" + spec_number(s.reconnect_s);
    if (!s.profile.empty()) t += ",profile=" + s.profile;
    return t;
  }
  std::string operator()(const ImuTkSpec& s) const {
    return "imu_tk:" + s.acc.string() + (s.gyro.empty() ? "" : "," + s.gyro.string());
  }
};

// The one scheme -> parser table: parse_source_spec and open_source's factories for these schemes
// (sources.cpp: one factory a scheme of spec_source_schemes()) both go through it.
struct SpecScheme {
  const char* name;
  SourceSpec (*parse)(const std::string& rest);
};
constexpr SpecScheme kSpecSchemes[] = {
    {"sim", [](const std::string& r) -> SourceSpec { return parse_sim_spec(r); }},
    {"iio", [](const std::string& r) -> SourceSpec { return parse_iio_source_spec(r); }},
    {"i2c", [](const std::string& r) -> SourceSpec { return parse_i2c_source_spec(r); }},
    {"serial", [](const std::string& r) -> SourceSpec { return parse_serial_spec(r); }},
    {"imu_tk",
     [](const std::string& r) -> SourceSpec {
       const auto [acc, gyro] = parse_imu_tk_spec(r);
       return ImuTkSpec{acc, gyro};
     }},
};

}  // namespace

std::vector<std::string> spec_source_schemes() {
  std::vector<std::string> out;
  for (const auto& s : kSpecSchemes) out.emplace_back(s.name);
  return out;
}

std::optional<SourceSpec> parse_source_spec(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return std::nullopt;
  const std::string scheme = spec.substr(0, colon), rest = spec.substr(colon + 1);
  for (const auto& s : kSpecSchemes) {
    if (scheme != s.name) continue;
    if (rest.empty()) throw InputError(spec, 0, "", "nothing after '" + scheme + ":'");
    return s.parse(rest);
  }
  return std::nullopt;
}

std::string format_source_spec(const SourceSpec& spec) { return std::visit(SpecWriter{}, spec); }

}  // namespace memsnav::io
