// `memsnav allan FILE --channel NAME`: Allan-family deviations, confidence intervals, noise fits,
// imu.yaml and figure. Parses options -> app::AllanRequest -> app::allan -> prints and writes.
#include <chrono>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "memsnav/app/allan.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/allan_io.hpp"
#include "option_parse.hpp"
#include "request_errors.hpp"

namespace allan_command {
namespace {

struct AllanArgs {
  std::string file;
  std::vector<std::string> channels;
  std::string kind = "oadev";
  std::string taus = "octave";
  std::optional<int> per_decade;
  std::optional<double> rate_hz;
  bool integrated = false;
  bool json = false;
  std::string plot;
  std::string imu_yaml;
  std::optional<double> max_gap_s;
  std::optional<memsnav::TimeAxisOptions::Duplicates> time_policy;
  std::size_t skip_rows = 0;
  std::string time_col;
  std::string unit;
  std::size_t max_exact_m = 0;  // 0 = automatic (see allan::StreamOptions)
  bool quiet = false;
};

// "0.1,1,10" -> seconds; a token that is no number is a usage error naming --taus.
std::vector<double> parse_tau_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    std::size_t pos = 0;
    double v = 0.0;
    try {
      v = std::stod(tok, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (pos != tok.size() || tok.empty())
      throw CLI::ValidationError("--taus", "'" + tok + "' is not a number of seconds (or octave, all)");
    out.push_back(v);
  }
  return out;
}

const memsnav::cli::OptionNames kOptions = {
    {"file", "file"},          {"channels", "--channel"},   {"time_column", "--time"},  {"rate_hz", "--rate"},
    {"kind", "--kind"},        {"taus", "--taus"},          {"taus_s", "--taus"},       {"per_decade", "--per-decade"},
    {"max_gap_s", "--max-gap-s"}, {"max_exact_m", "--max-exact-m"}, {"unit", "--unit"}};

void run(const AllanArgs& a) {
  using namespace memsnav;
  app::AllanRequest o;
  o.file = a.file;
  o.channels = a.channels;
  const auto kind = allan::parse_kind(a.kind);
  if (!kind) throw CLI::ValidationError("--kind", "unknown kind '" + a.kind + "' (oadev adev mdev hdev ohdev tdev)");
  o.kind = *kind;
  if (a.per_decade) {
    o.taus = app::TauGrid::per_decade;
    o.per_decade = *a.per_decade;
  } else if (a.taus == "octave") {
    o.taus = app::TauGrid::octave;
  } else if (a.taus == "all") {
    o.taus = app::TauGrid::all;
  } else {
    o.taus = app::TauGrid::list;
    o.taus_s = parse_tau_list(a.taus);
  }
  o.rate_hz = a.rate_hz;
  o.max_gap_s = a.max_gap_s;
  o.time_policy = a.time_policy;
  o.skip_rows = a.skip_rows;
  o.integrated = a.integrated;
  o.time_column = a.time_col;
  o.unit = a.unit;
  o.max_exact_m = a.max_exact_m;
  const auto t_start = std::chrono::steady_clock::now();
  if (!a.quiet)
    o.progress = [t_start](const std::string&, std::uint64_t rows, std::uint64_t) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      std::cerr << fmt::format("\rallan: {:.1f} M rows read ({:.1f} s)", static_cast<double>(rows) * 1e-6, s)
                << std::flush;
    };
  const app::AllanResult r = cli::run_request(kOptions, [&] { return app::allan(o); });
  if (!a.quiet && r.rows >= (std::uint64_t{1} << 20)) std::cerr << "\n";
  for (const auto& n : r.notes) std::cerr << "allan: note: " << n << "\n";
  for (const auto& g : r.gaps)
    std::cerr << fmt::format("allan: gap: {:.6g} s without samples before t = {:.6f} s (line {})\n", g.dt_s, g.t_s, g.line);
  if (a.json) {
    for (const auto& ch : r.channels) std::cout << io::allan_json(r, ch) << "\n";
  } else {
    std::cout << fmt::format("{}: {} rows, {:.6g} Hz ({}), {} segment(s), kind {}\n", r.file, r.rows, r.rate_hz,
                             r.rate_source, r.segments, allan::kind_name(r.kind));
    for (const auto& ch : r.channels) {
      const std::string unit = r.kind == allan::Kind::tdev ? ch.unit.label + "*s" : ch.unit.label;
      std::cout << fmt::format("\nchannel {} ({})\n{:>12} {:>12} {:>12} {:>12} {:>10} {:>6} {:>9}\n", ch.name, unit,
                               "tau (s)", "dev", "lo 68%", "hi 68%", "terms", "alpha", "edf");
      for (const auto& p : ch.points)
        std::cout << fmt::format("{:12.5g} {:12.5e} {:12.5e} {:12.5e} {:10} {:6} {:9.4g}{}\n", p.tau_s, p.dev, p.lo, p.hi,
                                 p.n_terms, p.alpha, p.edf, p.exact ? "" : " s");
      std::cout << "(dev, lo, hi in " << unit << "; alpha: S_y ~ f^alpha; 's' = strided subset of the overlapping terms)\n";
      std::cout << io::allan_fit_table(ch);
    }
  }
  if (!a.imu_yaml.empty()) {
    io::write_imu_yaml(a.imu_yaml, r);
    std::cerr << "allan: wrote " << a.imu_yaml << "\n";
  }
  if (!a.plot.empty()) {
    io::write_allan_plot(a.plot, r);
    std::cerr << "allan: wrote " << a.plot << "\n";
  }
}

const memsnav::cli::Registrar reg{"allan", [](CLI::App& root) {
  auto args = std::make_shared<AllanArgs>();
  auto* cmd = root.add_subcommand("allan",
      "Allan deviation (and family) of a rate or angle channel: confidence intervals, noise type, noise-term "
      "fits (Q, N, B, K), Kalibr imu.yaml, log-log figure. Streams the file (memory independent of its length).");
  cmd->add_option("file", args->file, "input: CSV/whitespace table, optionally .xz; one number per line; recording")
      ->required();
  cmd->add_option("--channel", args->channels,
                  "column name (repeat for several; unit from the suffix: _dps, _radps, _g, _mg, _mps2, _counts)");
  cmd->add_option("--kind", args->kind, "oadev|adev|mdev|hdev|ohdev|tdev (default oadev)");
  cmd->add_option("--taus", args->taus,
                  "octave (default) | all (every m, in memory) | comma list of averaging times in seconds");
  cmd->add_option("--per-decade", args->per_decade, "K averaging times per decade instead of octaves");
  cmd->add_option("--rate", args->rate_hz, "sample rate in Hz when the file has no time column (overrides it)");
  cmd->add_option("--time", args->time_col, "time column name (default: t_s, sec, time, timestamp, t_ns; _ns = ns)");
  cmd->add_flag("--integrated", args->integrated, "samples are integrated (angle/phase), not rate");
  cmd->add_flag("--json", args->json, "print one JSON object per channel on stdout");
  cmd->add_option("--plot", args->plot, "write the log-log figure (.png or .svg)");
  cmd->add_option("--imu-yaml", args->imu_yaml, "write a Kalibr imu.yaml from the gyro/accelerometer channels");
  cmd->add_option("--max-gap-s", args->max_gap_s,
                  "time step (s) above which the record is split (default 3 x median dt; 100 x mean dt when timestamps come in bursts)");
  cmd->add_option("--skip-rows", args->skip_rows, "lines to skip at the start of a table (a logger's truncated first line)");
  memsnav::cli::add_time_policy_option(*cmd, args->time_policy);
  cmd->add_option("--unit", args->unit, "channel unit when the name has no suffix: dps radps g mg mps2 counts V mV");
  cmd->add_option("--max-exact-m", args->max_exact_m,
                  "largest averaging factor computed with every overlapping term (default 0 = automatic: 2097152 for adev/oadev/hdev/ohdev, 32768 for mdev/tdev; larger factors use a stride)");
  cmd->add_flag("--quiet", args->quiet, "no progress on stderr");
  cmd->callback([args] { run(*args); });
}};

}  // namespace
}  // namespace allan_command
