#pragma once
// Where recorded frames go. `memsnav run` and `memsnav simulate` write through this interface, so a
// new store (the crash-safe recording store of the acquisition work) is one more implementation.
// Contract: open() once, write() frames in strictly increasing time, close() commits (the output
// appears complete under its name, or not at all). Destruction without close() aborts: nothing is left
// (except in the run store, which keeps every committed sample and marks the run incomplete).
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "memsnav/core/sample.hpp"

namespace memsnav::io {

class RecordingSink {
 public:
  virtual ~RecordingSink() = default;
  /// Start the recording with this layout and metadata. std::invalid_argument when the sink cannot
  /// represent the layout (e.g. a legacy folder needs acc_x_counts, acc_y_counts, gyro_z_counts).
  virtual void open(const Layout& layout, const RecordingInfo& info) = 0;
  /// Append one frame. std::invalid_argument when it would not read back (time not increasing,
  /// value not finite, count out of range).
  virtual void write(const Frame& frame) = 0;
  /// Commit: flush, sync and move into place. std::invalid_argument when no frame was written.
  virtual void close() = 0;
  /// Drop everything written so far (also what the destructor does without close()).
  virtual void abort() = 0;
  /// Frames written so far.
  virtual std::size_t frames() const = 0;
  /// Final path of the output (file or folder).
  virtual std::filesystem::path path() const = 0;
};

/// Options of open_sink.
struct SinkOptions {
  std::optional<int> adc_bits;  ///< counts range 0 .. 2^bits - 1 (legacy folders need it: default 10)
};

/// A sink from a spec: "csv:FILE", "legacy:DIR", "rundb:FILE" (io/run_store.hpp), or a bare path
/// (ending in .csv -> csv, .db -> run store, else a legacy folder). The sink is not yet open(). InputError for an empty spec or unknown scheme.
std::unique_ptr<RecordingSink> make_sink(const std::string& spec, const SinkOptions& options = {});

}  // namespace memsnav::io
