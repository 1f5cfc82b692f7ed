// `memsnav calibrate ...` was folded into `memsnav calib`. The old spelling stays as a hidden command
// that names the new one and exits 64 (usage), so scripts fail loudly instead of silently.
#include <iostream>
#include <map>
#include <string>

#include "command.hpp"

namespace calibrate_command {
namespace {

const std::map<std::string, std::string>& new_spellings() {
  static const std::map<std::string, std::string> m{
      {"bias", "memsnav calib bias FILE"},
      {"tumble", "memsnav calib tumble --plus-file FILE --minus-file FILE --channel C"},
      {"gyro-rate", "memsnav calib gyro-rate --still FILE --rotating FILE --rate-dps R"},
      {"rnull", "memsnav calib rnull --null0-V V"},
      {"capacitor", "memsnav calib capacitor --profile P --bandwidth-hz F"},
      {"nyquist", "memsnav calib nyquist"},
  };
  return m;
}

const memsnav::cli::Registrar reg{"calibrate", [](CLI::App& root) {
  auto* c = root.add_subcommand("calibrate", "");
  c->group("");           // hidden from the help listing
  c->set_help_flag();     // `calibrate X --help` gets the message too
  c->prefix_command();    // every argument after the old subcommand is accepted and ignored
  c->allow_extras();
  c->callback([c] {
    const auto rest = c->remaining();
    const std::string old = rest.empty() ? "" : rest.front();
    const auto& m = new_spellings();
    const auto it = m.find(old);
    std::cerr << "memsnav: error: memsnav calibrate was folded into memsnav calib: ";
    if (it != m.end()) {
      std::cerr << "use `" << it->second << "`\n";
    } else {
      std::cerr << "use `memsnav calib <new name>`:";
      for (const auto& [o, n] : m) std::cerr << "\n  memsnav calibrate " << o << "  ->  " << n;
      std::cerr << "\n";
    }
    memsnav::cli::set_exit_code(memsnav::cli::kExitUsage);
  });
}};

}  // namespace
}  // namespace calibrate_command
