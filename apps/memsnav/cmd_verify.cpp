// `memsnav verify RUN.db [--json]`: integrity, schema, ordered samples and counts of a run
// (app::verify_run, docs/run-store.md). Exit 0 when the run is ok (complete or not), 2 when it is not.
#include <fmt/core.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "memsnav/app/run_store_jobs.hpp"
#include "request_errors.hpp"

namespace verify_command {
namespace {

struct VerifyArgs {
  std::string file;
  bool json = false;
};

nlohmann::json to_json(const memsnav::app::VerifyRunResult& r) {
  const auto& s = r.summary;
  nlohmann::json j;
  j["ok"] = s.ok;
  j["samples"] = s.samples;
  j["complete"] = s.complete;
  j["file"] = r.file.string();
  j["schema_version"] = s.schema_version;
  j["problem"] = s.problem;
  j["events"] = s.events;
  j["first_t_s"] = static_cast<double>(s.first_t_ns) * 1e-9;
  j["last_t_s"] = static_cast<double>(s.last_t_ns) * 1e-9;
  nlohmann::json meta = nlohmann::json::object();
  for (const auto& [k, v] : s.meta) meta[k] = v;
  j["meta"] = meta;
  // The stored timing statistics as the JSON they are (text when a writer stored something else).
  const auto timing = nlohmann::json::parse(s.timing_json, nullptr, false);
  j["timing"] = s.timing_json.empty() ? nlohmann::json(nullptr) : timing.is_discarded() ? nlohmann::json(s.timing_json) : timing;
  return j;
}

void print_text(const memsnav::app::VerifyRunResult& r) {
  const auto& s = r.summary;
  fmt::print("{}: {}\n", r.file.string(), s.ok ? "ok" : "NOT OK");
  if (!s.ok) fmt::print("  problem: {}\n", s.problem);
  if (s.schema_version > 0) fmt::print("  schema version {}\n", s.schema_version);
  fmt::print("  samples: {}", s.samples);
  if (s.samples > 0)
    fmt::print(" from t = {:.6f} s to {:.6f} s ({:.3f} s)", static_cast<double>(s.first_t_ns) * 1e-9,
               static_cast<double>(s.last_t_ns) * 1e-9, static_cast<double>(s.last_t_ns - s.first_t_ns) * 1e-9);
  fmt::print("\n  complete: {}\n", s.complete ? "yes" : "no (the recorder did not close the run: every committed sample is kept)");
  fmt::print("  events: {}\n", s.events);
  for (const auto& [k, v] : s.meta) fmt::print("  {}: {}\n", k, v);
  if (!s.timing_json.empty()) fmt::print("  timing: {}\n", s.timing_json);
}

const memsnav::cli::Registrar reg{"verify", [](CLI::App& root) {
  auto args = std::make_shared<VerifyArgs>();
  auto* cmd = root.add_subcommand(
      "verify",
      "Check a run database (SQLite integrity check, schema version, samples in time order, sample count against\n"
      "the committed count) and print its summary: samples, time span, complete flag, events, metadata, timing.\n"
      "Exit 0 when the run is ok (also when incomplete: a run left by a crash keeps its committed samples),\n"
      "2 when it is damaged or not a run. See docs/run-store.md.");
  cmd->add_option("RUN", args->file, "Run database (.db) written by memsnav record / run")->required();
  cmd->add_flag("--json", args->json,
                "Print one JSON object {\"ok\", \"samples\", \"complete\", \"file\", \"schema_version\", \"problem\", "
                "\"events\", \"first_t_s\", \"last_t_s\", \"meta\", \"timing\"}");
  cmd->callback([args] {
    memsnav::app::VerifyRunRequest q;
    q.file = args->file;
    const auto r = memsnav::cli::run_request({{"file", "RUN"}}, [&] { return memsnav::app::verify_run(q); });
    if (args->json) fmt::print("{}\n", to_json(r).dump());
    else print_text(r);
    memsnav::cli::set_exit_code(r.summary.ok ? memsnav::cli::kExitOk : memsnav::cli::kExitBadInput);
  });
}};

}  // namespace
}  // namespace verify_command
