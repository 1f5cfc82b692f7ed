#pragma once
// Shared by the `memsnav calib <sub>` files (cmd_calib_*.cpp): each registers its subcommand with a
// CalibSubcommand, parses options into an app::*Request, calls the job through cli::run_request()
// (request_errors.hpp: a refused request field becomes a usage error naming the option) and prints.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "request_errors.hpp"

namespace memsnav::cli::calib {

/// Adds one subcommand to `memsnav calib`; `order` sets its place in the help listing.
struct CalibSubcommand {
  CalibSubcommand(int order, std::function<void(CLI::App& calib)> setup);
};

/// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> split_list(const std::string& s);

/// Progress lines of a job, to stderr (stdout stays the result).
app::ProgressFn stderr_progress();

/// JSON (with "stored_id" when id is set) or the text followed by "stored: <id>".
void print_json_or(bool as_json, const nlohmann::json& j, const std::string& text, const std::string& id);

}  // namespace memsnav::cli::calib
