#pragma once
// The one source interface. Replay of files, the simulator and (later) real devices all deliver Frames
// through it, so `memsnav run`, the pipeline and the estimators never know where data comes from.
// Two ways to pull: next() blocks until a frame or the end; poll() waits at most a timeout, so a
// consumer reading a device can notice Ctrl-C. File and generated sources never time out.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "memsnav/core/sample.hpp"

namespace memsnav {

class TimeAxisCheck;

enum class PollStatus {
  frame,    ///< `out` holds the next frame
  timeout,  ///< no frame within the timeout; call again
  end,      ///< end of data; every later call returns end too
};

/// Counters of a source since it was opened.
struct SourceStats {
  std::uint64_t frames = 0;          ///< frames delivered
  std::uint64_t sequence_gaps = 0;   ///< jumps in the sequence number (device counters)
  std::uint64_t dropped_frames = 0;  ///< frames lost in those jumps (sum of jump sizes - 1)
  std::uint64_t timeouts = 0;        ///< poll() calls that returned timeout
  std::uint64_t time_gaps = 0;       ///< time steps recorded as gaps by the source's time-axis check
  std::uint64_t duplicate_times = 0; ///< times equal to the previous one, kept or nudged (TimeAxisOptions)
};

/// Where the last delivered frame came from, for error messages about a frame (file:line).
struct SourcePosition {
  std::string file;      ///< file path, or the device/spec for generated data
  std::size_t line = 0;  ///< 1-based line of the last frame, 0 when not applicable
};

class Source {
 public:
  virtual ~Source() = default;
  /// Channel names/units of every Frame this source delivers; valid for the source's lifetime.
  virtual const Layout& layout() const = 0;
  /// Metadata (profile, nominal rate, device).
  virtual const RecordingInfo& info() const = 0;
  /// Fill `out` with the next frame; false at end of data. Implementations throw InputError on bad data.
  virtual bool next(Frame& out) = 0;
  /// Wait at most `timeout` for the next frame. The default calls next() (file and generated sources
  /// never wait) and numbers the frame when next() did not (see stamp()).
  virtual PollStatus poll(Frame& out, std::chrono::nanoseconds timeout);
  /// Counters since opening. The default reports what stamp() counted and the gaps of time_axis().
  virtual SourceStats stats() const;
  /// Where the last frame came from. The default names info().file or, when empty, info().device.
  virtual SourcePosition position() const;
  /// position().line without building the file name (per-frame use in streaming readers).
  virtual std::size_t position_line() const { return position().line; }
  /// The time-axis check of the source (gaps, median interval), or nullptr when it has none
  /// (generated data).
  virtual const TimeAxisCheck* time_axis() const { return nullptr; }

 protected:
  /// Sources call this once per delivered frame: sets out.seq to the running count and counts it.
  void stamp(Frame& out) { out.seq = stats_.frames++; }
  SourceStats stats_;  ///< counters kept by stamp(); sources may add to the others
};

/// Base of the sources that wait for a device (serial, IIO, I2C ADC): they implement poll(), and next()
/// is "poll until a frame" for them all, each wait 1 s long so the source's own checks (a vanished
/// device, bytes but no valid frame) run between waits. next() returns false once poll() says end.
class PollingSource : public Source {
 public:
  bool next(Frame& out) final;
  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override = 0;
};

}  // namespace memsnav
