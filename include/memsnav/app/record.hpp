#pragma once
// The `record` job (docs/record.md): read a source (a device, the simulator or a replayed recording,
// paced in real time) and write every frame into a crash-safe run database (io::RunStoreWriter), with
// the run's events (start, stop, recalibrate, state changes, navigator positions), metadata (profile,
// calibration, device, software version, units) and timing statistics (core/timing_stats.hpp).
// The report's run flow (run::RunFlow: calibrate the gyro, then the accelerometers, then gather) runs
// alongside, so the LEDs of a control panel and the live position follow the unit's state.
//
// Two layers: record(request, hooks) resolves the request (test bed, source, pacing, panel, run store)
// and calls execute_record(source, sink, options, hooks), the loop itself, which writes through the
// plain RecordingSink interface and hands events and metadata to hooks (record() routes them into the
// run store; tests and a telemetry publisher can watch the same hooks).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/core/timing_stats.hpp"
#include "memsnav/io/controls.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/run/run_flow.hpp"

namespace memsnav::app {

/// Telemetry of the recording unit to an incident's broker (docs/telemetry.md, `record --publish`):
/// navigation state at rate_hz of data time and the run's start/stop/recalibrate events, QoS 1, with the
/// last will "offline". Publishing never holds up recording: the run store keeps everything whatever the
/// link does, and what the broker did not acknowledge is sent again after a reconnect (same seq).
struct PublishRequest {
  std::string broker_url;             ///< mqtt://HOST:PORT or mqtts://HOST:PORT
  std::string unit;                   ///< unit name (topic level, broker login by default)
  std::string incident;               ///< incident id (topic level)
  std::string username;               ///< broker login ("" = the unit name)
  std::optional<std::filesystem::path> password_file;  ///< broker password: the file's first line
  std::optional<std::filesystem::path> ca_file;        ///< TLS trust anchor for mqtts://
  double rate_hz = 2.0;               ///< state messages per second of data time, Hz (0 = every state)
  double linger_s = 5.0;              ///< at the end, wait at most this long for acknowledgements, s
};

/// What `memsnav record` asks for; every field is named by RequestError when refused.
struct RecordRequest {
  std::string source_spec;            ///< io::open_source spec (sim:, replay:FILE, serial:, iio:, i2c:, a file)
  std::filesystem::path out;          ///< run database to create; must not exist
  double duration_s = 0.0;            ///< data time to record, s (0 = until stop or the end of the source)
  bool fast = false;                  ///< sim: and replay: as fast as possible instead of in real time
  std::string mode = "tethered";      ///< "tethered" or "standalone" (report 5.4)
  std::string controls = "none";      ///< io::make_control_panel spec; "none" = no panel, Start at once
  std::string method = "legacy";      ///< navigator run alongside (nav::navigator_names()), or "none"
  std::string testbed = "testbed-2007";  ///< test-bed profile (ADC, sensitivities, rate, calibration points)
  std::size_t points = 0;             ///< calibration points per phase; 0 = the test bed's
  std::uint64_t seed = 1;             ///< for sources that draw random numbers (sim:)
  double rate_hz = 0.0;               ///< sample rate of generated sources, Hz (0 = the test bed's)
  double position_every_s = 1.0;      ///< data time between stored "position" events, s (0 = none)
  double state_every_s = 0.1;         ///< data time between hooks.on_state calls while recording, s
  std::int64_t max_in_flight_ns = 100'000'000;  ///< run store transaction bound, ns of data
  std::optional<PublishRequest> publish;  ///< telemetry to an incident broker (nullopt: none)
};

/// The recorder's state as handed to hooks.on_state (the tethered display, a telemetry publisher).
struct RecordState {
  std::int64_t t_ns = 0;                   ///< data time of the last frame, ns
  run::State state = run::State::Idle;     ///< the run flow's state (LED meaning, report 5.1)
  std::optional<run::Position> position;   ///< navigator position (n frame, m; heading deg, clockwise)
  std::uint64_t frames = 0;                ///< frames written so far
  double elapsed_s = 0.0;                  ///< data time since the first written frame, s
};

struct RecordHooks {
  /// After every run store transaction: total samples committed (durable) so far.
  std::function<void(std::uint64_t committed)> on_commit;
  /// State changes and, while recording, every state_every_s of data.
  std::function<void(const RecordState&)> on_state;
  /// Every event, as it is stored.
  std::function<void(const io::RunEvent&)> on_event;
  /// Every metadata key, as it is stored.
  std::function<void(const std::string& key, const std::string& value)> on_meta;
  /// Number of stop requests so far (SIGINT/SIGTERM): 1 stops cleanly, 2 or more aborts hard (what
  /// was committed stays, the run is marked incomplete). Polled at least every 50 ms.
  std::function<int()> stop_requests;
};

/// Resolved settings of execute_record.
struct RecordOptions {
  std::string mode = "tethered";
  std::int64_t duration_ns = 0;                 ///< 0 = unlimited
  std::optional<run::RunConfig> navigation;     ///< nullopt: no navigator
  io::ControlPanel* panel = nullptr;            ///< nullptr or a panel without buttons: Start at once
  /// While waiting for Start, read and drop the source's frames (live and paced sources, so a device
  /// buffer does not overflow); false for --fast, where reading would consume the recording.
  bool drain_before_start = true;
  std::int64_t position_every_ns = 1'000'000'000;  ///< 0 = no position events
  std::int64_t state_every_ns = 100'000'000;
  TimingOptions timing;
  std::vector<std::pair<std::string, std::string>> meta;  ///< stored right after open()
};

struct RecordResult {
  std::filesystem::path out;
  std::uint64_t frames = 0;               ///< frames written
  std::uint64_t committed = 0;            ///< samples committed (record(): the run store's count)
  bool complete = false;                  ///< run closed normally (false after a hard abort)
  bool aborted = false;                   ///< second stop request
  std::string stop_reason;                ///< "stop requested", "stop button", "duration", "end of source", "aborted"
  std::uint64_t frames_before_start = 0;  ///< frames read and dropped while waiting for Start
  TimingSummary timing;                   ///< of the written frames
  SourceStats source;                     ///< the source's own counters
  std::string timing_json;                ///< what is stored with set_timing
  run::State state = run::State::Idle;    ///< final state of the run flow
  std::optional<run::Position> position;  ///< final navigator position (processed at Stop)
  std::string navigation_note;            ///< why there is no position ("" when there is one)
  std::uint64_t events = 0;               ///< events stored
  /// Telemetry counters at the end (request.publish given): messages produced, acknowledged by the
  /// broker, still pending when the linger ran out, re-sent, dropped (backfill buffer full), reconnects.
  struct Published {
    std::uint64_t produced = 0, acknowledged = 0, pending = 0, resent = 0, dropped = 0, reconnects = 0;
  };
  std::optional<Published> published;
};

/// Record `source` into `sink` (opened here with the source's layout; not closed: the caller stores
/// the timing and closes, or aborts when result.aborted). Throws InputError for bad data from the
/// source (file, line and field), std::runtime_error from the sink (full disk). Units: see the fields.
RecordResult execute_record(Source& source, io::RecordingSink& sink, const RecordOptions& options,
                            const RecordHooks& hooks = {});

/// Timing summary + source counters as the JSON object text stored in the run (docs/record.md).
std::string timing_json(const TimingSummary& timing, const SourceStats& source);

/// The whole job: validate, open the source (paced unless fast), the panel and the run store, record,
/// store timing, close. RequestError naming the field ("out" exists, "mode", "method", "duration_s",
/// "source_spec"), InputError from the source or the control panel spec. After a hard abort the result has
/// aborted = true and complete = false (committed data stays readable).
RecordResult record(const RecordRequest& request, const RecordHooks& hooks = {});

}  // namespace memsnav::app
