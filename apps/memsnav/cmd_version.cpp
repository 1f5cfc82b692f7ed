// `memsnav info`: what this build is and where its data lives.
#include <iostream>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/data_dir.hpp"

namespace {
const memsnav::cli::Registrar reg{"info", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("info", "Print version, build and data locations");
  cmd->callback([] {
    std::cout << "memsnav " << MEMSNAV_VERSION << "\nexecutable: " << memsnav::io::executable_path().string() << "\n";
    try {
      std::cout << "data: " << memsnav::io::data_dir().string() << "\n";
    } catch (const memsnav::InputError& e) {
      std::cout << "data: not found (" << e.message() << ")\n";  // info still reports the rest
    }
  });
}};
}  // namespace
