// memsnav: one executable, thin subcommands (see command.hpp). This file only parses and maps errors
// to exit codes.
#include <algorithm>
#include <exception>
#include <iostream>
#include <utility>
#include <vector>

#include "command.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::cli {
namespace {
std::vector<std::pair<std::string, CommandSetup>>& registry() {
  static std::vector<std::pair<std::string, CommandSetup>> r;
  return r;
}
int g_exit_code = kExitOk;

// CLI11 converts "-1" into an unsigned option by wrapping it to 2^64-1 (an `experiment --runs -1` that
// never ends). Every unsigned option, on every subcommand, refuses a sign instead: a usage error.
void refuse_negative_unsigned(CLI::App& app) {
  const CLI::Validator non_negative(
      [](std::string& text) -> std::string {
        const auto p = text.find_first_not_of(" \t");
        if (p != std::string::npos && text[p] == '-') return "must be a non-negative whole number, got " + text;
        return {};
      },
      "");
  for (CLI::Option* o : app.get_options()) {
    if (o->get_type_name().rfind("UINT", 0) == 0) o->check(non_negative);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_negative_unsigned(*sub);
}
}  // namespace

Registrar::Registrar(std::string name, CommandSetup setup) { registry().emplace_back(std::move(name), std::move(setup)); }
void set_exit_code(int code) { g_exit_code = code; }
int exit_code() { return g_exit_code; }

}  // namespace memsnav::cli

int main(int argc, char** argv) {
  using namespace memsnav::cli;
  CLI::App app{"memsnav: MEMS accelerometer/gyroscope test bed, sensor characterization and dead reckoning.\n"
               "The 2007 WPI firefighter-locator test bed (ADXL203 + ADXRS150 + 10-bit ADC) in software."};
  app.set_version_flag("--version", std::string("memsnav ") + MEMSNAV_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  auto& reg = registry();
  std::sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  try {
    // Inside the try: a subcommand's help text may name bundled files (data folder lookup can fail).
    for (auto& [name, setup] : reg) setup(app);
    refuse_negative_unsigned(app);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  } catch (const memsnav::app::RequestError& e) {
    // A subcommand that forgot cli::run_request(): still a bad request (usage), named by its field.
    std::cerr << "memsnav: error: request field '" << e.field() << "': " << e.message() << "\n";
    return kExitUsage;
  } catch (const memsnav::InputError& e) {
    std::cerr << "memsnav: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "memsnav: error: " << e.what() << "\n";
    return kExitInternal;
  }
  return exit_code();
}
