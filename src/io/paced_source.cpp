#include "memsnav/io/paced_source.hpp"

#include <cmath>
#include <stdexcept>
#include <thread>

namespace memsnav::io {

PaceClock PaceClock::steady() {
  PaceClock c;
  c.now_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  c.sleep_ns = [](std::int64_t ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); };
  return c;
}

PacedSource::PacedSource(std::unique_ptr<Source> inner, double speed, PaceClock clock)
    : inner_(std::move(inner)), speed_(speed), clock_(std::move(clock)) {
  if (!inner_) throw std::invalid_argument("PacedSource: no source");
  set_speed(speed);
  if (!clock_.now_ns || !clock_.sleep_ns) throw std::invalid_argument("PacedSource: incomplete clock");
}

void PacedSource::set_speed(double speed) {
  if (!std::isfinite(speed) || speed < 0.0) throw std::invalid_argument("PacedSource: speed must be >= 0");
  speed_ = speed;
  anchored_ = false;
}

bool PacedSource::next(Frame& out) {
  for (;;) {
    const PollStatus st = poll(out, std::chrono::seconds(1));
    if (st == PollStatus::frame) return true;
    if (st == PollStatus::end) return false;
  }
}

PollStatus PacedSource::poll(Frame& out, std::chrono::nanoseconds timeout) {
  if (!have_pending_) {
    if (ended_) return PollStatus::end;
    const PollStatus st = inner_->poll(pending_, timeout);
    if (st == PollStatus::end) {
      ended_ = true;
      return st;
    }
    if (st == PollStatus::timeout) return st;  // counted by the inner source
    have_pending_ = true;
  }
  if (speed_ > 0.0) {
    const std::int64_t now = clock_.now_ns();
    if (!anchored_) {
      anchored_ = true;
      wall0_ns_ = now;
      data0_ns_ = pending_.t_ns;
    }
    const double ahead = static_cast<double>(pending_.t_ns - data0_ns_) / speed_;
    const std::int64_t due = wall0_ns_ + static_cast<std::int64_t>(std::llround(ahead));
    const std::int64_t wait = due - now;
    if (wait > timeout.count()) {
      if (timeout.count() > 0) clock_.sleep_ns(timeout.count());
      ++timeouts_;
      return PollStatus::timeout;
    }
    if (wait > 0) clock_.sleep_ns(wait);
  }
  out = pending_;
  have_pending_ = false;
  return PollStatus::frame;
}

SourceStats PacedSource::stats() const {
  SourceStats s = inner_->stats();
  s.timeouts += timeouts_;
  return s;
}

}  // namespace memsnav::io
