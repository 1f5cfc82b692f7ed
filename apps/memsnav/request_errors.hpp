#pragma once
// The CLI's half of the request-error contract (include/memsnav/app/request.hpp): an app job names the
// request field it refuses ("rate_hz", "plus_g[1]"); the subcommand names its option ("--rate",
// "--plus-g[1]"). Every subcommand calls its job through run_request().
//
// Exit-code rule: a request value that is out of range, missing or contradictory is a bad command line,
// so it leaves as a usage error (exit 64), exactly like CLI11's own validation of an option. Bad contents
// of a file the request points at stay InputError(file, line, field, message) (exit 2).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <map>
#include <string>

#include "memsnav/app/request.hpp"

namespace memsnav::cli {

/// Request field -> option spelling, for the fields whose option is not "--" + field with '_' as '-'
/// (a positional argument is given by its name, "FILE").
using OptionNames = std::map<std::string, std::string>;

/// The option for a request field: "acc_cols" -> "--acc-cols", "plus_g[1]" -> "--plus-g[1]" (the index
/// names which of a repeated option), a field listed in names -> its entry (index kept); "" stays "".
inline std::string option_for(const std::string& field, const OptionNames& names = {}) {
  if (field.empty()) return "";
  const auto br = field.find('[');
  const std::string base = field.substr(0, br), index = br == std::string::npos ? "" : field.substr(br);
  if (const auto it = names.find(base); it != names.end()) return it->second + index;
  std::string opt = "--" + base;
  std::replace(opt.begin(), opt.end(), '_', '-');
  return opt + index;
}

/// Runs job(); an app::RequestError from it becomes a usage error (CLI::ValidationError, exit 64) whose
/// message starts with the option (option_for(field, names)) followed by the job's message (just the
/// message when the field is empty).
template <class Job>
auto run_request(const OptionNames& names, Job&& job) -> decltype(job()) {
  try {
    return job();
  } catch (const app::RequestError& e) {
    const std::string option = option_for(e.field(), names);
    if (option.empty()) throw CLI::ValidationError(e.message());  // a request as a whole ("nothing to do")
    throw CLI::ValidationError(option, e.message());
  }
}

/// run_request with every option spelt "--" + field.
template <class Job>
auto run_request(Job&& job) -> decltype(job()) {
  return run_request(OptionNames{}, job);
}

}  // namespace memsnav::cli
