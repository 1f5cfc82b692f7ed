#include "memsnav/core/debounce.hpp"

#include <stdexcept>

namespace memsnav {

Debouncer::Debouncer(std::int64_t hold_ns, bool initial) : hold_ns_(hold_ns), settled_(initial), raw_(initial) {
  if (hold_ns < 0) throw std::invalid_argument("debounce hold time must be >= 0 ns");
}

void Debouncer::input(std::int64_t t_ns, bool level) {
  if (last_t_ns_ && t_ns < *last_t_ns_) throw std::invalid_argument("debouncer input times must not decrease");
  last_t_ns_ = t_ns;
  if (level == raw_) return;
  // A new burst starts when the contact leaves the settled level after having been quiet for the hold
  // time; edges within a burst keep its first time.
  if (raw_ == settled_ && (!onset_ns_ || t_ns - last_change_ns_ >= hold_ns_)) onset_ns_ = t_ns;
  raw_ = level;
  last_change_ns_ = t_ns;
}

std::optional<DebouncedEdge> Debouncer::update(std::int64_t now_ns) {
  if (raw_ == settled_) return std::nullopt;
  if (now_ns - last_change_ns_ < hold_ns_) return std::nullopt;
  settled_ = raw_;
  const DebouncedEdge e{settled_, onset_ns_.value_or(last_change_ns_)};
  onset_ns_.reset();
  return e;
}

std::optional<std::int64_t> Debouncer::deadline_ns() const {
  if (raw_ == settled_) return std::nullopt;
  return last_change_ns_ + hold_ns_;
}

}  // namespace memsnav
