#include "nav_cli.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <system_error>

#include "memsnav/io/channel_map.hpp"
#include "memsnav/io/nav_config.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/navigator.hpp"
#include "option_parse.hpp"

namespace memsnav::cli::nav_cli {

void add_nav_options(CLI::App& cmd, NavOptions& o) {
  cmd.add_option("--method", o.method, "Navigator: " + nav::navigator_list() + " (default zupt-ins)");
  std::string bundled;
  for (const auto& n : io::bundled_nav_configs()) bundled += (bundled.empty() ? "" : ", ") + n;
  cmd.add_option("--config", o.configs,
                 "Navigation configuration YAML (keys with units, docs/navigation.md), or a bundled one by name (" +
                     (bundled.empty() ? std::string("none") : bundled) +
                     "); repeat to merge in order, e.g. --config foot-mounted --config imu.yaml (memsnav allan "
                     "--imu-yaml). Default: the built-in defaults (= foot-mounted)");
  cmd.add_option("--rate", o.rate_hz,
                 "Sample rate, Hz: the times of a table without a time column; with timestamps it is checked "
                 "against them (a mismatch is an error)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--column-map", o.column_map,
                 "Which column is which channel, in which unit and sign (docs/nav_data.md): \"t=Time (s), "
                 "acc_x=Accelerometer X (g), acc_y=-Accelerometer Y (g), gyro_z=-c6:dps\"; also channel_map: in a "
                 "--config file");
  cmd.add_option("--column-units", o.column_units,
                 "Units of columns whose names carry none: \"gyro_x=dps,acc_x=g\" or \"*=g\"");
  cmd.add_option("--time-column", o.time_column,
                 "Time column name (default: t_s, sec, time, ...; \"none\" = use --rate)");
  cmd.add_option("--skip-rows", o.skip_rows, "Lines to skip at the start of a table (a logger's truncated first line)");
  add_time_policy_option(cmd, o.time_policy);
  cmd.add_flag("--quiet", o.quiet, "No progress on stderr");
}

app::NavigateRequest make_request(const NavOptions& o, const std::string& source) {
  app::NavigateRequest q;
  q.source = source;
  q.method = o.method;
  for (const auto& c : o.configs) q.config_files.push_back(io::resolve_nav_config(c));
  q.rate_hz = o.rate_hz;
  q.source_options.column_units = o.column_units;
  if (!o.column_map.empty()) q.source_options.channel_map = io::parse_channel_map(o.column_map, "--column-map");
  q.source_options.time_column = o.time_column;
  q.source_options.skip_rows = o.skip_rows;
  q.source_options.check_profile = false;  // navigation needs no sensor profile
  q.source_options.time_policy = o.time_policy;
  if (!o.quiet && ::isatty(STDERR_FILENO))
    q.progress = [](const std::string& what, std::uint64_t done, std::uint64_t) {
      std::cerr << fmt::format("\r{}: {} samples", what, done) << std::flush;
    };
  return q;
}

const OptionNames& option_names() {
  static const OptionNames n{{"source", "FILE"},
                             {"sources", "FILE"},
                             {"rate_hz", "--rate"},
                             {"config_files", "--config"},
                             {"trajectory_out", "--trajectory"},
                             {"plot_out", "--plot"},
                             {"rate_tolerance", "--rate"},
                             {"reference", "--reference"},
                             {"references", "--reference"}};
  return n;
}

std::string check_source_arg(const std::string& v) {
  std::error_code ec;
  if (std::filesystem::exists(v, ec)) return {};
  const auto colon = v.find(':');
  const auto schemes = io::source_schemes();
  if (colon != std::string::npos && std::find(schemes.begin(), schemes.end(), v.substr(0, colon)) != schemes.end())
    return {};
  return "no such file or folder: " + v;
}

std::string with_unit(std::optional<double> v, const char* unit, int digits) {
  if (!v) return "n/a";
  return fmt::format("{:.{}g} {}", *v, digits, unit);
}

}  // namespace memsnav::cli::nav_cli
