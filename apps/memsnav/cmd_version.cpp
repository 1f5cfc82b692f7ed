// `memsnav info`: what this build is and where its data lives.
#include <iostream>
#include <string>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/data_dir.hpp"

namespace version_command {
namespace {
const memsnav::cli::Registrar reg{"info", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("info", "Print version, build and data locations");
  cmd->callback([] {
    std::cout << "memsnav " << MEMSNAV_VERSION << "\nexecutable: " << memsnav::io::executable_path().string() << "\n";
    std::string data;
    try {
      data = memsnav::io::data_dir().string();
    } catch (const memsnav::InputError& e) {
      data = "not found (" + e.message() + ")";  // info still reports the rest
    }
    std::cout << "data: " << data << "\n";
  });
}};
}  // namespace
}  // namespace version_command
