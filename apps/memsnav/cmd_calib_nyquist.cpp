// `memsnav calib nyquist`: the report's 6.2 aliasing check (app::calib_nyquist); exit 1 on a warning.
#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "command.hpp"
#include "memsnav/app/calib_design.hpp"

namespace memsnav::cli::calib {
namespace calib_nyquist_command {
namespace {

const CalibSubcommand sub{92, [](CLI::App& calib) {
  struct A {
    app::NyquistRequest q;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("nyquist",
                                 "Report 6.2 aliasing check: sensor bandwidth 1/(2 pi R C) must not exceed fs/2. Exit 1 on a warning");
  c->add_option("--testbed", q.testbed, "Test-bed file (both sensors with their fitted capacitors)");
  c->add_option("--profile", q.profile, "One sensor profile instead of a test bed (needs --C-uF, default: its eval-board C)");
  c->add_option("--C-uF", q.C_uF, "Fitted capacitor, uF (with --profile)")->check(CLI::PositiveNumber);
  c->add_option("--rate-hz", q.rate_hz, "Sampling rate, Hz (default: 1 / the test bed's sample interval)")->check(CLI::PositiveNumber);
  c->add_flag("--json", a->as_json, "Print JSON");
  c->callback([a] {
    const auto r = run_request({{"C_uF", "--C-uF"}}, [&] { return app::calib_nyquist(a->q); });
    nlohmann::json j = nlohmann::json::array();
    std::string text;
    for (const auto& k : r.checks) {
      j.push_back({{"sensor", k.sensor}, {"C_F", k.capacitor_F}, {"bandwidth_hz", k.bandwidth_hz},
                   {"bandwidth_worst_hz", k.bandwidth_worst_hz}, {"sample_rate_hz", k.sample_rate_hz},
                   {"nyquist_hz", k.nyquist_hz}, {"ok", k.ok}, {"ok_worst_case", k.ok_worst_case},
                   {"gain_at_nyquist", k.gain_at_nyquist}, {"aliased_noise_fraction", k.aliased_noise_fraction},
                   {"message", k.message}});
      text += k.message + "\n";
      if (!k.ok) std::cerr << "memsnav: " << k.message << "\n";
    }
    print_json_or(a->as_json, nlohmann::json{{"checks", j}, {"warning", r.warning}}, text, "");
    if (r.warning) set_exit_code(kExitFailure);
  });
}};

}  // namespace
}  // namespace calib_nyquist_command
}  // namespace memsnav::cli::calib
