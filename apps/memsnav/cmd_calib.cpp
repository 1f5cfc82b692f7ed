// `memsnav calib ...`: calibration, from the report's own formulas (bias, +-1 g tumble, gyro rate,
// R_NULL, capacitor, Nyquist) to multi-position IMU calibration, rate table, temperature compensation,
// applying a stored calibration and synthetic recordings. One file per subcommand (cmd_calib_*.cpp);
// this one holds the `calib` command and the helpers they share (calib_cli.hpp).
#include <algorithm>
#include <iostream>
#include <sstream>
#include <utility>

#include "calib_cli.hpp"
#include "command.hpp"

namespace memsnav::cli::calib {
namespace {
std::vector<std::pair<int, std::function<void(CLI::App&)>>>& subcommands() {
  static std::vector<std::pair<int, std::function<void(CLI::App&)>>> s;
  return s;
}
}  // namespace

CalibSubcommand::CalibSubcommand(int order, std::function<void(CLI::App& calib)> setup) {
  subcommands().emplace_back(order, std::move(setup));
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(tok);
  return out;
}

app::ProgressFn stderr_progress() {
  return [](const std::string& what, std::uint64_t, std::uint64_t) { std::cerr << what << "\n"; };
}

void print_json_or(bool as_json, const nlohmann::json& j, const std::string& text, const std::string& id) {
  if (as_json) {
    nlohmann::json out = j;
    if (!id.empty()) out["stored_id"] = id;
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << text;
    if (!id.empty()) std::cout << "stored: " << id << "\n";
  }
}

namespace {
const Registrar reg{"calib", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("calib",
                                  "Calibration: the report's formulas (bias, tumble, gyro-rate, rnull, capacitor, nyquist) and "
                                  "beyond (multi-position, rate-table, thermal, apply, simulate); see docs/calibration*.md");
  cmd->require_subcommand(1);
  auto& subs = subcommands();
  std::stable_sort(subs.begin(), subs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, setup] : subs) setup(*cmd);
}};
}  // namespace

}  // namespace memsnav::cli::calib
