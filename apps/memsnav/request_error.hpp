#pragma once
// The CLI side of app::RequestError: the job names the request field ("per_decade", "plus_g[1]"); the
// subcommand names its option ("--per-decade"), and the error becomes a usage error (exit 64, the
// option named first) like any other bad command line.
#include <CLI/CLI.hpp>
#include <initializer_list>
#include <string>
#include <utility>

#include "memsnav/app/request.hpp"

namespace memsnav::cli {

/// field -> option spelling of one subcommand.
using OptionNames = std::initializer_list<std::pair<const char*, const char*>>;

/// Rethrows e as a CLI usage error naming the option of e.field() (an index "[i]" is dropped; an
/// unmapped field is shown as it is).
[[noreturn]] inline void throw_as_usage(const app::RequestError& e, OptionNames names) {
  std::string field = e.field();
  if (const auto p = field.find('['); p != std::string::npos) field.resize(p);
  std::string option = field;
  for (const auto& [f, o] : names)
    if (field == f) option = o;
  throw CLI::ValidationError(option, e.message());
}

/// Runs job(); a RequestError from it becomes a usage error naming the option (see throw_as_usage).
template <class Job>
auto with_option_names(OptionNames names, Job&& job) -> decltype(job()) {
  try {
    return job();
  } catch (const app::RequestError& e) {
    throw_as_usage(e, names);
  }
}

}  // namespace memsnav::cli
