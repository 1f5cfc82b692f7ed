#pragma once
// Real-time pacing of a recorded or generated source: frame k is delivered when the wall clock since
// the first frame reaches (t_k - t_0) / speed. `memsnav record` paces `sim:` and `replay:FILE` this way,
// so a recording or the simulator behaves like a device (poll() times out between frames and a stop
// request is noticed while "waiting for the ADC"). "replay:FILE" = any recording through io::open_source,
// paced at its own time stamps (registered in sources.cpp).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "memsnav/core/source.hpp"

namespace memsnav::io {

/// The wall clock of a PacedSource (replaced in tests).
struct PaceClock {
  /// Monotonic now, ns.
  std::function<std::int64_t()> now_ns;
  /// Sleep for this long, ns (> 0).
  std::function<void(std::int64_t)> sleep_ns;
  /// std::chrono::steady_clock and std::this_thread::sleep_for.
  static PaceClock steady();
};

class PacedSource : public Source {
 public:
  /// speed: data seconds per wall second (1 = real time; 0 = as fast as possible, no waiting).
  /// Throws std::invalid_argument for a null source or a negative / non-finite speed.
  explicit PacedSource(std::unique_ptr<Source> inner, double speed = 1.0, PaceClock clock = PaceClock::steady());

  const Layout& layout() const override { return inner_->layout(); }
  const RecordingInfo& info() const override { return inner_->info(); }
  /// Blocks until the next frame is due.
  bool next(Frame& out) override;
  /// Waits at most `timeout` for the next frame to become due; timeout when it is not due by then.
  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override;
  /// The inner source's counters, plus the timeouts of this pacing.
  SourceStats stats() const override;
  SourcePosition position() const override { return inner_->position(); }
  std::size_t position_line() const override { return inner_->position_line(); }
  const TimeAxisCheck* time_axis() const override { return inner_->time_axis(); }

  /// Change the speed (0 = as fast as possible); the schedule restarts at the next frame.
  void set_speed(double speed);
  double speed() const { return speed_; }
  Source& inner() { return *inner_; }
  const Source& inner() const { return *inner_; }

 private:
  bool fetch();  // reads the next inner frame into pending_; false at end
  std::unique_ptr<Source> inner_;
  double speed_;
  PaceClock clock_;
  Frame pending_{};
  bool have_pending_ = false;
  bool ended_ = false;
  bool anchored_ = false;
  std::int64_t wall0_ns_ = 0, data0_ns_ = 0;
  std::uint64_t timeouts_ = 0;
};

}  // namespace memsnav::io
