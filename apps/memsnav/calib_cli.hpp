#pragma once
// Shared by the `memsnav calib <sub>` files (cmd_calib_*.cpp): each registers its subcommand with a
// CalibSubcommand, parses options into an app::*Request, calls the job through run_job() (which turns
// an app::RequestError naming a request field into an InputError naming the option) and prints.
#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::cli::calib {

/// Adds one subcommand to `memsnav calib`; `order` sets its place in the help listing.
struct CalibSubcommand {
  CalibSubcommand(int order, std::function<void(CLI::App& calib)> setup);
};

/// Request field -> option where the option is not "--" + the field with '_' as '-'.
using OptionNames = std::map<std::string, std::string>;

/// "--acc-cols" for "acc_cols", "--plus[1]" for "plus[1]", renames first; "" stays "".
std::string option_for(const std::string& field, const OptionNames& renames = {});

/// Calls job(); an app::RequestError becomes InputError("<command line>", 0, option, message) (exit 2).
template <class Job>
auto run_job(Job&& job, const OptionNames& renames = {}) -> decltype(job()) {
  try {
    return job();
  } catch (const app::RequestError& e) {
    throw InputError("<command line>", 0, option_for(e.field(), renames), e.message());
  }
}

/// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> split_list(const std::string& s);

/// Progress lines of a job, to stderr (stdout stays the result).
app::ProgressFn stderr_progress();

/// JSON (with "stored_id" when id is set) or the text followed by "stored: <id>".
void print_json_or(bool as_json, const nlohmann::json& j, const std::string& text, const std::string& id);

}  // namespace memsnav::cli::calib
