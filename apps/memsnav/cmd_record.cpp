// `memsnav record`: a source into a crash-safe run database (docs/record.md). This file parses options,
// installs the SIGINT/SIGTERM handlers, calls app::record and prints: a line `committed N` after every
// transaction (flushed, so a watcher can check afterwards that every sample reported committed is in
// the file); on a terminal one status line refreshed in place instead; tethered: the live state and
// position (report 5.4's HyperTerminal view).
#include <fmt/core.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "memsnav/app/record.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/nav/navigator.hpp"
#include "option_parse.hpp"
#include "publish_cli.hpp"
#include "request_errors.hpp"

namespace record_command {
namespace {

volatile std::sig_atomic_t g_stops = 0;
extern "C" void on_stop_signal(int) {
  if (g_stops < 100) g_stops = g_stops + 1;
}

// SIGINT and SIGTERM count stop requests while recording; the previous handlers come back on exit.
struct StopSignals {
  struct sigaction old_int {}, old_term {};
  StopSignals() {
    g_stops = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

// What is printed while recording.
class Console {
 public:
  explicit Console(bool tethered) : tethered_(tethered), tty_(::isatty(STDOUT_FILENO) == 1) {}

  void committed(std::uint64_t n) {
    committed_ = n;
    if (tty_) return redraw();
    std::fprintf(stdout, "committed %llu\n", static_cast<unsigned long long>(n));
    std::fflush(stdout);
  }
  void state(const memsnav::app::RecordState& s) {
    last_ = s;
    have_state_ = true;
    if (tty_) redraw();
  }
  void event(const memsnav::io::RunEvent& e) {
    if (!tethered_) return;
    if (e.kind != "state" && e.kind != "position" && e.kind != "recalibrate") return;
    const auto d = nlohmann::json::parse(e.detail_json, nullptr, false);
    std::string line;
    if (e.kind == "state") {
      const auto to = d.value("to", std::string());
      line = fmt::format("[{}] LED {}", to, describe_led(to));
      if (d.contains("reason")) line += " - " + d["reason"].get<std::string>();
    } else if (e.kind == "position") {
      if (tty_) return;  // the status line shows it
      line = fmt::format("t = {:.3f} s: X = {:.4f} m, Y = {:.4f} m, heading = {:.2f} deg", memsnav::ns_to_seconds(e.t_ns),
                         d.value("x_m", 0.0), d.value("y_m", 0.0), d.value("heading_deg", 0.0));
    } else {
      line = "recalibrate pressed";
    }
    if (tty_) {
      std::fprintf(stdout, "\r\033[K%s\n", line.c_str());
      redraw();
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }
  void end_line() {
    if (tty_ && drawn_) std::fputs("\n", stdout);
    std::fflush(stdout);
  }

 private:
  static std::string describe_led(const std::string& name) {
    using memsnav::run::State;
    for (const State s : {State::Idle, State::Communicating, State::CalibratingGyro, State::CalibratingAccelerometers,
                          State::Gathering, State::Processing, State::Done, State::Failed})
      if (memsnav::run::state_name(s) == name) return memsnav::run::led_description(s);
    return name;
  }
  void redraw() {
    std::string line = fmt::format("committed {}", committed_);
    if (have_state_) {
      line += fmt::format("  [{}] t = {:.1f} s", memsnav::run::state_name(last_.state), last_.elapsed_s);
      if (tethered_ && last_.position)
        line += fmt::format("  X = {:.3f} m  Y = {:.3f} m  heading = {:.1f} deg", last_.position->x_m,
                            last_.position->y_m, last_.position->heading_deg);
    }
    std::fprintf(stdout, "\r\033[K%s", line.c_str());
    std::fflush(stdout);
    drawn_ = true;
  }
  bool tethered_, tty_;
  bool drawn_ = false, have_state_ = false;
  std::uint64_t committed_ = 0;
  memsnav::app::RecordState last_{};
};

void print_summary(const memsnav::app::RecordResult& r) {
  const auto& t = r.timing;
  fmt::print("Recorded {} samples into {} ({}; stopped: {})\n", r.committed, r.out.string(),
             r.complete ? "complete" : "incomplete", r.stop_reason);
  if (t.frames >= 2)
    fmt::print("Timing: {:.3f} Hz, interval mean {:.3f} ms, std {:.3f} ms, min {:.3f} ms, max {:.3f} ms; "
               "{} gaps over {:.3f} ms; {} dropped frames\n",
               t.rate_hz, t.interval_mean_s * 1e3, t.interval_std_s * 1e3, t.interval_min_s * 1e3,
               t.interval_max_s * 1e3, t.gaps, t.gap_threshold_s * 1e3, t.dropped_frames);
  if (r.position)
    fmt::print("Final position: X = {:.4f} m, Y = {:.4f} m, heading = {:.2f} deg ({} samples)\n", r.position->x_m,
               r.position->y_m, r.position->heading_deg, r.position->samples);
  else if (!r.navigation_note.empty())
    fmt::print("No position: {}\n", r.navigation_note);
  if (r.published) memsnav::cli::print_published(*r.published);
}

void run_record(const memsnav::app::RecordRequest& q) {
  namespace app = memsnav::app;
  Console console(q.mode == "tethered");
  app::RecordHooks hooks;
  hooks.on_commit = [&](std::uint64_t n) { console.committed(n); };
  hooks.on_state = [&](const app::RecordState& s) { console.state(s); };
  hooks.on_event = [&](const memsnav::io::RunEvent& e) { console.event(e); };
  hooks.stop_requests = [] { return static_cast<int>(g_stops); };
  StopSignals signals;
  app::RecordResult r;
  try {
    memsnav::cli::OptionNames names{{"source_spec", "--source"}, {"duration_s", "--duration"}, {"rate_hz", "--rate"}};
    memsnav::cli::PublishOptions::add_names(names);
    r = memsnav::cli::run_request(names, [&] { return app::record(q, hooks); });
  } catch (...) {
    console.end_line();
    throw;
  }
  console.end_line();
  if (!r.navigation_note.empty() && r.navigation_note.rfind("navigator off", 0) == 0)
    fmt::print(stderr, "memsnav record: {}\n", r.navigation_note);
  print_summary(r);
  if (r.aborted) {
    fmt::print(stderr, "memsnav record: aborted by a second interrupt; {} samples committed, run marked incomplete\n",
               r.committed);
    memsnav::cli::set_exit_code(130);
  }
}

const memsnav::cli::Registrar reg{"record", [](CLI::App& root) {
  auto q = std::make_shared<memsnav::app::RecordRequest>();
  auto out = std::make_shared<std::string>();
  auto* cmd = root.add_subcommand(
      "record",
      "Record a source into a crash-safe run database (SQLite, WAL): every frame, the run's events and\n"
      "metadata, timing statistics. Prints `committed N` after every transaction (N = samples durable so far).\n"
      "Ctrl-C or SIGTERM stops cleanly (run complete); a second Ctrl-C aborts (committed data stays, run\n"
      "marked incomplete, exit 130). See docs/record.md.");
  cmd->add_option("--source", q->source_spec,
                  "sim:SCENARIO (paced in real time), replay:FILE (any recording at its own time stamps),\n"
                  "serial:PORT, iio:DEVICE, i2c:BUS:ADDR, or any recording spec (read as fast as it reads)")
      ->required();
  cmd->add_option("--out", *out, "Run database to create (RUN.db); must not exist")->required();
  cmd->add_option("--duration", q->duration_s, "Data time to record, s; default 0 = until Stop or the end of the source")
      ->check(memsnav::cli::at_least(0.0, "s"));
  cmd->add_flag("--fast", q->fast, "sim: and replay: as fast as possible instead of in real time");
  cmd->add_option("--mode", q->mode,
                  "tethered: live state and position on the console; standalone: no live output (report 5.4);\n"
                  "default tethered")
      ->check(CLI::IsMember({"tethered", "standalone"}));
  cmd->add_option("--controls", q->controls,
                  "Buttons and LEDs: none (Start at once), console, gpio:CHIP:start=L,stop=L,...; default none");
  cmd->add_option("--method", q->method,
                  "Navigator run alongside: " + memsnav::nav::navigator_list() + ", or none; default legacy");
  cmd->add_option("--testbed", q->testbed, "Test-bed profile (ADC, sensitivities, rate); default testbed-2007");
  cmd->add_option("--points", q->points, "Calibration points per phase; default: the test bed's (50)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", q->seed, "Seed for sources that draw random numbers (sim:); default 1");
  cmd->add_option("--rate", q->rate_hz, "Sample rate of generated sources, Hz; default: the test bed's (1 / 0.165 s)")
      ->check(memsnav::cli::at_least(0.0, "Hz"));
  auto publish = std::make_shared<memsnav::cli::PublishOptions>(cmd);
  cmd->callback([q, out, publish] {
    q->out = *out;
    q->publish = publish->request();
    run_record(*q);
  });
}};

}  // namespace
}  // namespace record_command
