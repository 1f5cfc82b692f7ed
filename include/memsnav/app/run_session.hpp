#pragma once
// The `run` job: drives a run::RunFlow from a Source, stores everything in a run folder and processes
// it (docs/run.md). Layout of a finished run folder:
//   run.db                   the run store (io::RunStoreWriter): every frame used after Start, the state
//                            log, calibrations, result and timing statistics; always written
//   trajectory.csv           the track of a navigator other than legacy (app::process on the legacy files)
//   run.json                 manifest (source, test bed, points, samples, state/LED log, calibrations,
//                            result, run_db, memsnav version)
// and with legacy_files (the report's layout, `--legacy-files`; always written and checked against
// the streaming result, then removed without it):
//   raw.csv                  every frame used after Start (calibration + gathering), CSV recording format
//   timing.txt accelx.txt accely.txt gyro.txt   the gathered samples in the report's legacy layout
//   cal.txt                  biases of the first calibration, V (report 5.2.1)
//   accelxcal.txt ... yposition.txt   the pipeline's intermediate files (method legacy)
//   segment-K/               only when Recalibrate happened: each segment as its own legacy folder
// The folder is built under "<name>.partial" and renamed when everything succeeded; on any failure
// the partial folder is removed and the error rethrown, so a folder without ".partial" is complete.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "memsnav/app/record.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/core/clipping.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/run/run_flow.hpp"

namespace memsnav::app {

struct RunSessionOptions {
  run::RunConfig config;                     ///< N, M, pipeline constants, method (navigator)
  std::string source_spec;                   ///< recorded in run.json
  std::string testbed;                       ///< test-bed profile name, recorded in run.json
  std::filesystem::path runs_dir = "runs";   ///< parent of runs/<UTC timestamp>/ when out is unset
  std::optional<std::filesystem::path> out;  ///< exact run folder (must not exist or be empty)
  std::string mode = "tethered";             ///< "tethered" or "standalone" (recorded; printing is the hooks')
  std::size_t progress_every = 10;           ///< call hooks.progress every K gathered samples (0 = never)
  double start_delay_s = 0.0;                ///< Start when data time reaches first frame + this, s (0 = at once)
  std::size_t recalibrate_every = 0;         ///< scripted Recalibrate every K gathered samples (0 = never)
  std::uint64_t seed = 1;                    ///< recorded in run.json (the source already used it)
  bool legacy_files = false;                 ///< keep raw.csv and the report's text files next to run.db
  std::string version;                       ///< memsnav version string for run.json
};

struct RunSessionHooks {
  std::function<void(const run::Transition&)> transition;  ///< every state change (LEDs, tethered log)
  std::function<void(const run::GatheredSample&)> progress;  ///< every progress_every gathered samples
  /// Number of interrupts (SIGINT) so far; 1 acts as Stop, 2 or more aborts the run.
  std::function<int()> interrupts;
  /// Every frame used after Start: the flow's state, and while gathering the position after the frame
  /// (the same RecordState `record` gives its hooks; a telemetry publisher follows it).
  std::function<void(const RecordState&)> state;
};

struct RunOutcome {
  run::Position position;          ///< final position (n frame), heading clockwise positive
  std::filesystem::path folder;    ///< the finished run folder
  nlohmann::json manifest;         ///< what run.json contains
  ClipSummary clipped;             ///< frames received with a clipped channel (run.json "clipped")
  /// Telemetry counters at the end (request.publish given), as `record` reports them.
  std::optional<RecordResult::Published> published;
};

/// Thrown when the run was aborted by a second interrupt, or stopped by the first one before anything
/// was gathered (the partial folder is already removed).
class RunAborted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Run the whole flow on an open source (Start is issued by the session: replay sources have no
/// button). Throws RequestError for a bad option (field named: "out", "method"), InputError for bad data
/// or a source too short to calibrate (partial folder removed), RunAborted on a second interrupt,
/// std::runtime_error for file-system failures.
RunOutcome execute_run(Source& source, const RunSessionOptions& options, const RunSessionHooks& hooks = {});

/// What `memsnav run` asks for; every field named as RequestError reports it.
struct RunSessionRequest {
  std::string source_spec;                   ///< io::open_source spec (legacy:DIR, csv:FILE, path, sim:...)
  std::string testbed = "testbed-2007";      ///< test-bed profile: ADC, sensitivities, calibration points, rate
  std::size_t points = 0;                    ///< calibration points per phase; 0 = the test bed's
  std::size_t samples = 0;                   ///< samples to gather; 0 = until Stop or the end of the source
  std::string method = "legacy";             ///< navigator (nav::navigator_names())
  double threshold_mps2 = 0.0;               ///< legacy threshold, m/s^2; 0 = off
  std::string mode = "tethered";             ///< "tethered" or "standalone"
  std::filesystem::path runs_dir = "runs";
  std::optional<std::filesystem::path> out;
  std::size_t progress_every = 10;           ///< hooks.progress every K gathered samples (0 = never)
  double start_delay_s = 0.0;                ///< s
  std::size_t recalibrate_every = 0;         ///< scripted Recalibrate every K gathered samples (0 = never)
  std::uint64_t seed = 1;                    ///< for sources that draw random numbers
  bool legacy_files = false;                 ///< keep raw.csv and the report's text files next to run.db
  /// Telemetry to an incident's broker, as `record --publish` (fields named "publish.*" when refused).
  std::optional<PublishRequest> publish;
};

/// Load the test bed, open the source, run. Errors as execute_run.
RunOutcome run_session(const RunSessionRequest& request, const RunSessionHooks& hooks = {});

/// "YYYYmmddTHHMMSSZ" for now (UTC), the run folder name.
std::string utc_timestamp_compact();

}  // namespace memsnav::app
