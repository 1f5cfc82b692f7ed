#pragma once
// Subcommand registry. Each cmd_*.cpp defines one static Registrar that adds its subcommand to the
// root CLI11 app; main() knows none of them by name. A subcommand's callback returns its exit status
// through set_exit_code(); errors are thrown (memsnav::InputError for bad input) and mapped by main().
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace memsnav::cli {

/// Adds one subcommand (with options and callback) to the root app.
using CommandSetup = std::function<void(CLI::App& root)>;

struct Registrar {
  Registrar(std::string name, CommandSetup setup);
};

/// Exit status the process returns after the subcommand's callback has run (default 0).
void set_exit_code(int code);
int exit_code();

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     ///< the job ran but a check failed (e.g. spec-check FAIL)
inline constexpr int kExitBadInput = 2;    ///< bad input data / configuration (InputError)
inline constexpr int kExitUsage = 64;      ///< bad command line (CLI11 parse error)
inline constexpr int kExitInternal = 70;   ///< unexpected exception

}  // namespace memsnav::cli
