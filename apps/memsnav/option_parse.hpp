#pragma once
// Option texts with a structure of their own ("F1,F2", "x=FILE") parsed into typed request fields.
// Syntax errors are usage errors naming the option; the values' ranges are checked by the job.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "memsnav/core/time_axis.hpp"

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

/// The one definition of the duplicated-timestamp policy of every command that reads recordings:
/// --time-policy refuse|keep|nudge|rate into `policy` (io::SourceOptions::time_policy; another word is a
/// usage error naming the option), and --keep-duplicate-times, the same as --time-policy keep.
inline void add_time_policy_option(CLI::App& cmd, std::optional<TimeAxisOptions::Duplicates>& policy) {
  cmd.add_option_function<std::string>(
         "--time-policy", [&policy](const std::string& v) { policy = duplicates_from_name(v); },
         "Timestamp equal to the previous one (a logger clock coarser than its rate): refuse (default; an "
         "error naming the line), keep (accepted and counted; times then only never decrease), nudge (1 us "
         "after the previous time: times strictly increase, no sample dropped), rate (times rebuilt from "
         "--rate, else from the file's mean rate, anchored at the first time; the logger's times must stay "
         "within 16 periods + 1 % of the elapsed time of the rebuilt ones; a stream needs --rate). The x-io "
         "NGIMU format nudges unless a policy is given")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return duplicates_from_name(v) ? std::string() : "expected " + duplicates_names() + ", got '" + v + "'";
          },
          "POLICY"));
  cmd.add_flag_callback("--keep-duplicate-times", [&policy] { policy = TimeAxisOptions::Duplicates::keep; },
                        "Same as --time-policy keep");
}

}  // namespace memsnav::cli
