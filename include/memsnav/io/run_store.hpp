#pragma once
// The run store: one run = one SQLite database (WAL mode), written so that a power cut or kill -9 loses
// at most the transaction in flight (about 100 ms of data) and never what was reported committed.
// Schema (versioned, docs/run-store.md): meta (key/value: schema_version, profile, calibration, device,
// software version, units, layout), channels, samples, events, timing, state (complete flag).
// RunStoreWriter is a RecordingSink, so `memsnav record` / `run` / `simulate` write through the same
// interface as the CSV and legacy sinks; "rundb:FILE.db" (and a bare *.db path) reads a run back through
// io::open_source, so every command that takes a recording takes a run.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/io/sink.hpp"

namespace memsnav::io {

struct SourceOptions;

/// Newest schema this build writes; opening reads every version from 1 up to it.
inline constexpr int kRunStoreSchemaVersion = 1;

struct RunStoreOptions {
  /// Commit when the buffered frames span at least this much data time, ns (the in-flight bound).
  std::int64_t max_in_flight_ns = 100'000'000;
  /// ... or when this many frames are buffered (whichever first), frames.
  std::size_t max_in_flight_frames = 4096;
  /// Called after every commit with the total number of samples committed so far (the `committed N`
  /// line of `memsnav record`). Called on the writing thread, after the transaction is durable.
  std::function<void(std::uint64_t committed)> on_commit;
  /// adc_bits for the counts range check of written frames (nullopt: unchecked).
  std::optional<int> adc_bits;
};

/// One event of a run (start, stop, recalibrate, state changes, navigator outputs, errors).
struct RunEvent {
  std::int64_t t_ns = 0;      ///< data time of the event, ns (same clock as the samples)
  std::string kind;           ///< "start", "stop", "recalibrate", "state", "position", "error", ...
  std::string detail_json;    ///< JSON object text with the event's fields ("{}" when none)
};

/// Writes a run. open() creates the database (refuses an existing file: InputError naming it), write()
/// buffers and commits in bounded transactions, close() commits the rest and marks the run complete.
/// Destruction or abort() without close() commits what is buffered and leaves the run marked
/// incomplete (a run store never throws data away; contrast the file sinks). A run that cannot be
/// created (no write permission, read-only or full file system) or a failed write (full disk, removed
/// card) throws InputError naming the file and the SQLite error; everything committed before stays
/// readable.
class RunStoreWriter : public RecordingSink {
 public:
  explicit RunStoreWriter(std::filesystem::path path, RunStoreOptions options = {});
  ~RunStoreWriter() override;
  void open(const Layout& layout, const RecordingInfo& info) override;
  void write(const Frame& frame) override;
  void close() override;
  void abort() override;
  std::size_t frames() const override;
  std::filesystem::path path() const override;

  /// Add a metadata key (calibration used, software version, ...); committed with the next transaction.
  void set_meta(const std::string& key, const std::string& value);
  /// Add an event; committed with the next transaction (so it is ordered with the samples around it).
  void add_event(const RunEvent& event);
  /// Store the source's counters and timing statistics (JSON object text); replaces earlier ones.
  void set_timing(const std::string& timing_json);
  /// Commit what is buffered now (e.g. before a slow step). Returns the committed total.
  std::uint64_t flush();
  /// Samples committed so far.
  std::uint64_t committed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What verify_run finds.
struct RunSummary {
  bool ok = false;                 ///< database opens, integrity_check ok, schema known, samples ordered
  std::uint64_t samples = 0;       ///< samples readable
  bool complete = false;           ///< close() was reached (false: the recorder died or was stopped hard)
  int schema_version = 0;
  std::string problem;             ///< first problem found ("" when ok)
  std::int64_t first_t_ns = 0, last_t_ns = 0;  ///< time span of the samples, ns
  std::uint64_t events = 0;
  std::vector<std::pair<std::string, std::string>> meta;  ///< every meta row
  std::string timing_json;         ///< what set_timing stored ("" when none)
};

/// Open a run read-only-or-recover and check it: a run left by a crash is recovered (SQLite rolls back
/// the unfinished transaction; the run stays marked incomplete). Never throws for a damaged file:
/// ok = false and problem say what is wrong. Throws InputError only when the file does not exist.
RunSummary verify_run(const std::filesystem::path& path);

/// The events of a run, in time order. InputError for a file that is not a run.
std::vector<RunEvent> read_run_events(const std::filesystem::path& path);
/// The events of one kind whose detail holds an integer "seq" in [from_seq, to_seq], in seq order (the
/// telemetry messages a unit recorded, read back to answer a resend request: docs/telemetry.md). Works
/// on a run still being written (committed events only). InputError for a file that is not a run.
std::vector<RunEvent> read_run_events(const std::filesystem::path& path, const std::string& kind,
                                      std::uint64_t from_seq, std::uint64_t to_seq);

/// Source over a run's samples ("rundb:FILE"): layout and info from the run's metadata. InputError
/// naming the file for anything that is not a readable run. No test-bed bits or profile check.
std::unique_ptr<Source> open_run_source(const std::filesystem::path& path);
/// The same with the reading options of open_source: the time-axis policy (options.time), the
/// profile check (check_profile, testbed) and the ADC bits the run's "adc_bits" must agree with
/// (table_adc_bits, else adc_bits; InputError naming the file and field "adc_bits" when not).
/// Frames carry the stored seq and saturation bits; position().line is the 1-based sample number.
std::unique_ptr<Source> open_run_source(const std::filesystem::path& path, const SourceOptions& options);

/// True when the file starts with the SQLite header (used by open_source for bare paths).
bool looks_like_run_store(const std::filesystem::path& path);

}  // namespace memsnav::io
