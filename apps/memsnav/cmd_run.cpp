// `memsnav run`: the test-bed flow of report 5.3/5.4 (wait for Start, calibrate gyro then
// accelerometers on N points each, gather M samples or until Stop, store, process, print the final
// position). The flow is run::RunFlow (pure); storage and processing are app::run_session. docs/run.md.
// This file parses options, installs the SIGINT handler, calls the job and prints.
#include <fmt/core.h>

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "memsnav/app/run_session.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/data_dir.hpp"
#include "memsnav/nav/navigator.hpp"
#include "publish_cli.hpp"
#include "request_errors.hpp"

namespace run_command {
namespace {

volatile std::sig_atomic_t g_interrupts = 0;
extern "C" void on_sigint(int) {
  if (g_interrupts < 100) g_interrupts = g_interrupts + 1;
}

struct RunArgs {
  std::string source;
  std::string testbed = "testbed-2007";
  std::size_t points = 0;  // 0 = the test bed's calibration_points
  std::size_t samples = 0;
  std::string mode = "tethered";
  std::string runs_dir = "runs";
  std::string out;
  bool json = false;
  std::uint64_t seed = 1;
  double start_delay_s = 0.0;
  bool auto_start = false;
  std::size_t every = 10;
  double threshold_mps2 = 0.0;
  std::size_t recalibrate_every = 0;
  std::string method = "legacy";
  bool legacy_files = false;
  std::optional<memsnav::app::PublishRequest> publish;
};

std::string default_source() { return "csv:" + memsnav::io::data_path("data/sample-run.csv").string(); }

// Restores the previous SIGINT handler on scope exit.
struct SigintScope {
  struct sigaction old {};
  SigintScope() {
    g_interrupts = 0;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;  // a blocked read resumes; the run loop checks the flag at the next frame
    sigaction(SIGINT, &sa, &old);
  }
  ~SigintScope() { sigaction(SIGINT, &old, nullptr); }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;
};

void run(const RunArgs& a) {
  namespace app = memsnav::app;
  namespace run = memsnav::run;
  app::RunSessionRequest q;
  q.source_spec = a.source.empty() ? default_source() : a.source;
  q.testbed = a.testbed;
  q.points = a.points;
  q.samples = a.samples;
  q.method = a.method;
  q.threshold_mps2 = a.threshold_mps2;
  q.mode = a.mode;
  q.runs_dir = a.runs_dir;
  if (!a.out.empty()) q.out = a.out;
  q.progress_every = a.every;
  q.start_delay_s = a.auto_start ? 0.0 : a.start_delay_s;
  q.recalibrate_every = a.recalibrate_every;
  q.seed = a.seed;
  q.legacy_files = a.legacy_files;
  q.publish = a.publish;

  const bool tethered = a.mode == "tethered";
  const bool talk = tethered && !a.json;
  app::RunSessionHooks hooks;
  if (talk) {
    hooks.transition = [](const run::Transition& t) {
      fmt::print(stderr, "[{}] LED {}{}\n", run::state_name(t.to), run::led_description(t.to),
                 t.reason.empty() ? "" : " - " + t.reason);
    };
    hooks.progress = [](const run::GatheredSample& s) {
      fmt::print("t = {:.3f} s, sample {}: X = {:.4f} m, Y = {:.4f} m, heading = {:.2f} deg\n",
                 memsnav::ns_to_seconds(s.t_ns), s.index + 1, s.position.x_m, s.position.y_m,
                 s.position.heading_deg);
      std::fflush(stdout);
    };
  }
  hooks.interrupts = [] { return static_cast<int>(g_interrupts); };
  SigintScope sig;
  app::RunOutcome r;
  try {
    memsnav::cli::OptionNames names{{"method", "--method"}, {"out", "--out"}, {"mode", "--mode"},
                                    {"start_delay_s", "--start-delay"}, {"threshold_mps2", "--threshold"},
                                    {"source_spec", "--source"}, {"config.calibration_points", "--points"}};
    memsnav::cli::PublishOptions::add_names(names);
    r = memsnav::cli::run_request(names, [&] { return app::run_session(q, hooks); });
  } catch (const app::RunAborted& e) {
    fmt::print(stderr, "memsnav run: {}\n", e.what());
    memsnav::cli::set_exit_code(130);
    return;
  }
  if (a.json) {
    std::cout << r.manifest.dump(2) << "\n";
    return;
  }
  fmt::print("Final position: X = {:.4f} m, Y = {:.4f} m, heading = {:.2f} deg ({} samples{})\n", r.position.x_m,
             r.position.y_m, r.position.heading_deg, r.position.samples,
             a.method == "legacy" ? "" : ", method " + a.method);
  if (r.clipped.any()) fmt::print("Warning: {}\n", r.clipped.describe());
  fmt::print("Run folder: {}\n", r.folder.string());
  if (r.published) memsnav::cli::print_published(*r.published);
}

const memsnav::cli::Registrar reg{"run", [](CLI::App& root) {
  auto a = std::make_shared<RunArgs>();
  auto* cmd = root.add_subcommand(
      "run",
      "The test-bed flow (report 5.3/5.4): Start, calibrate the gyro on N frames, then the accelerometers on the\n"
      "next N frames, gather M samples (or until Stop = Ctrl-C, or the end of the source), store everything in a\n"
      "run folder (run.db: the run store; run.json; --legacy-files: also raw.csv, legacy timing/accelx/accely/gyro.txt,\n"
      "cal.txt and the intermediate files), process,\n"
      "print the final position in m and the heading in deg (clockwise positive). Replay sources start at once.\n"
      "A second Ctrl-C aborts and stores nothing. See docs/run.md.");
  cmd->add_option("--source", a->source,
                  "Data source: legacy:DIR, csv:FILE, a bare path (folder = legacy, file = csv), or a registered\n"
                  "scheme such as sim:SCENARIO; default: the bundled recording data/sample-run.csv");
  cmd->add_option("--method", a->method,
                  "Navigator that integrates the gathered samples: " + memsnav::nav::navigator_list() +
                      "; default legacy (the report's pipeline, 5.2). Non-legacy methods write trajectory.csv\n"
                      "instead of the pipeline's intermediate files");
  cmd->add_option("--testbed", a->testbed,
                  "Test-bed profile (name in profiles/ or a path): ADC bits/vref and sensitivities; default testbed-2007");
  cmd->add_option("--points", a->points,
                  "Calibration points N per phase (gyro, then accelerometers), samples; default: the test bed's "
                  "calibration_points (50, report 5.2.1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--samples", a->samples,
                  "Samples M to gather after calibration; default 0 = until Stop or the end of the source")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mode", a->mode,
                  "tethered: print the LED state and the position while gathering; standalone: print only errors and\n"
                  "the final line (report 5.4); default tethered")
      ->check(CLI::IsMember({"tethered", "standalone"}));
  cmd->add_option("--every", a->every, "Tethered: print the position every K gathered samples; default 10")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--runs-dir", a->runs_dir, "Parent folder of runs/<UTC timestamp>/; default runs");
  cmd->add_option("--out", a->out, "Exact run folder instead of <runs-dir>/<UTC timestamp> (must not exist or be empty)");
  cmd->add_flag("--legacy-files", a->legacy_files,
                "Keep the report's layout next to run.db: raw.csv, timing/accelx/accely/gyro.txt, cal.txt, the\n"
                "pipeline's intermediate files, segment-K/ (docs/run.md)");
  cmd->add_flag("--json", a->json, "Print the run manifest (run.json) on stdout instead of text");
  cmd->add_option("--seed", a->seed, "Seed passed to sources that draw random numbers (sim:...); default 1");
  cmd->add_flag("--auto-start", a->auto_start,
                "Press Start as soon as the source is open (the default unless --start-delay is given; this flag\n"
                "overrides --start-delay). Replay and simulated sources have no button: the app presses Start");
  cmd->add_option("--start-delay", a->start_delay_s,
                  "Press Start when the data time reaches the first frame's + this many s (frames before are the\n"
                  "red 'communicating' state and are dropped); default 0")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threshold", a->threshold_mps2,
                  "Zero accelerations with |a| below this, m/s^2 (report 5.2.4 used 0.15); default 0 = off")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--recalibrate-every", a->recalibrate_every,
                  "Press Recalibrate every K gathered samples (report 6.x: every 50 points); the unit must be still\n"
                  "then; default 0 = never")
      ->check(CLI::NonNegativeNumber);
  auto publish = std::make_shared<memsnav::cli::PublishOptions>(cmd);
  cmd->callback([a, publish] {
    a->publish = publish->request();
    run(*a);
  });
}};

}  // namespace
}  // namespace run_command
