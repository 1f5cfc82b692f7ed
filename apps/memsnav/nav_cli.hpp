#pragma once
// Options shared by `memsnav navigate` and `memsnav evaluate` (cmd_navigate.cpp, cmd_evaluate.cpp): the
// method, configuration files, how to read a table, and their translation into app::NavigateRequest.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/navigate.hpp"
#include "request_errors.hpp"

namespace memsnav::cli::nav_cli {

struct NavOptions {
  std::string method = "zupt-ins";
  std::vector<std::string> configs;  ///< paths or bundled names, applied in order
  std::optional<double> rate_hz;
  std::string column_units;
  std::string column_map;
  std::string time_column;
  std::size_t skip_rows = 0;
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  bool quiet = false;
};

/// Adds --method, --config, --rate, --column-map, --column-units, --time-column, --skip-rows, --time-policy
/// (with --keep-duplicate-times),
/// --quiet to cmd.
void add_nav_options(CLI::App& cmd, NavOptions& o);

/// A request with the shared options filled in (configuration names resolved: InputError exit 2 when
/// a file is missing) and progress on stderr unless quiet.
app::NavigateRequest make_request(const NavOptions& o, const std::string& source);

/// Request field -> option, for run_request.
const OptionNames& option_names();

/// A source argument that is neither an existing path nor "scheme:..." of a registered scheme: a usage
/// error's message, or "" when acceptable.
std::string check_source_arg(const std::string& v);

/// Number with its unit ("0.0123 m"); "n/a" for nullopt.
std::string with_unit(std::optional<double> v, const char* unit, int digits = 4);

}  // namespace memsnav::cli::nav_cli
