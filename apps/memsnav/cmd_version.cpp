// `memsnav info`: what this build is and where its data lives.
#include <iostream>

#include "command.hpp"

namespace {
const memsnav::cli::Registrar reg{"info", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("info", "Print version, build and data locations");
  cmd->callback([] {
    std::cout << "memsnav " << MEMSNAV_VERSION << "\nsource: " << MEMSNAV_SOURCE_DIR << "\n";
  });
}};
}  // namespace
