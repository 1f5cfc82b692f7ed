#pragma once
// The CLI's half of the request-error contract (include/memsnav/app/request.hpp): an app job names
// the request field it refuses; the subcommand turns it into its own option spelling and an input
// error (exit 2), so the library never mentions command-line options.
#include <initializer_list>
#include <string>
#include <utility>

#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::cli {

/// Runs job(); an app::RequestError becomes InputError("<command line>", 0, OPTION, message) with
/// OPTION looked up in field_to_option (the field itself when not listed); an indexed field
/// ("switches[2]") matches its base name.
template <typename Job>
auto with_options(std::initializer_list<std::pair<const char*, const char*>> field_to_option, Job&& job) {
  try {
    return job();
  } catch (const app::RequestError& e) {
    std::string opt = e.field();
    const std::string base = e.field().substr(0, e.field().find('['));
    for (const auto& [field, option] : field_to_option)
      if (base == field) opt = option;
    throw InputError("<command line>", 0, opt, e.message());
  }
}

}  // namespace memsnav::cli
