#pragma once
// Option texts with a structure of their own ("F1,F2", "x=FILE") parsed into typed request fields.
// Syntax errors are usage errors naming the option; the values' ranges are checked by the job.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <utility>

namespace memsnav::cli {

/// "F1,F2" in Hz -> {F1, F2}.
inline std::pair<double, double> parse_band_option(const std::string& text, const std::string& option) {
  const auto p = text.find(',');
  const auto num = [&](const std::string& t) {
    std::size_t pos = 0;
    double v = 0.0;
    try {
      v = std::stod(t, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (t.empty() || pos != t.size()) throw CLI::ValidationError(option, "expected F1,F2 in Hz, got '" + text + "'");
    return v;
  };
  if (p == std::string::npos) throw CLI::ValidationError(option, "expected F1,F2 in Hz, got '" + text + "'");
  return {num(text.substr(0, p)), num(text.substr(p + 1))};
}

/// "KEY=VALUE" -> {KEY, VALUE}; without '=' -> {"", text} unless key_required.
inline std::pair<std::string, std::string> split_key_option(const std::string& text, const std::string& option,
                                                            bool key_required, const std::string& form = "KEY=FILE") {
  const auto p = text.find('=');
  if (p == std::string::npos) {
    if (key_required) throw CLI::ValidationError(option, "expected " + form + ", got '" + text + "'");
    return {"", text};
  }
  return {text.substr(0, p), text.substr(p + 1)};
}

/// A number option that must be at least `lo` (e.g. a duration): "--duration-s: must be >= 0 s, got -3".
/// Empty description, so the help text stays the option's own.
inline CLI::Validator at_least(double lo, const std::string& unit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", lo);
  return CLI::Validator(
      [lo, unit, lo_text = std::string(buf)](std::string& text) -> std::string {
        std::size_t pos = 0;
        double v = 0.0;
        try {
          v = std::stod(text, &pos);
        } catch (const std::exception&) {
          pos = 0;
        }
        if (pos == 0 || !(v >= lo)) return "must be >= " + lo_text + (unit.empty() ? "" : " " + unit) + ", got " + text;
        return {};
      },
      "");
}

}  // namespace memsnav::cli
