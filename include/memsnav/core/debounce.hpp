#pragma once
// Debouncing of one mechanical contact (a push button on a GPIO line). Pure: the caller feeds raw level
// changes with their times and asks, at a time of its choosing, whether a debounced change has settled.
// A raw level counts once it has stayed unchanged for `hold_ns`; a glitch that returns to the settled
// level within that time is no change at all. The time reported for a change is the first raw edge of
// its bounce burst, which is when the user actually pressed.
#include <cstdint>
#include <optional>

namespace memsnav {

/// A settled change of a debounced contact.
struct DebouncedEdge {
  bool level = false;    ///< the new settled level (true = pressed / active)
  std::int64_t t_ns = 0; ///< time of the first raw edge of the burst that led to it, ns
};

class Debouncer {
 public:
  /// hold_ns: time a raw level must stay unchanged to count, ns (>= 0; 0 = every change counts at
  /// once). initial: the settled level at start. Throws std::invalid_argument for hold_ns < 0.
  explicit Debouncer(std::int64_t hold_ns, bool initial = false);
  /// A raw level observed at t_ns (an edge event or a sample; repeats of the current level are
  /// ignored). Times must not decrease: throws std::invalid_argument otherwise.
  void input(std::int64_t t_ns, bool level);
  /// The settled change by now_ns, if any (at most one per call; call again after a change).
  std::optional<DebouncedEdge> update(std::int64_t now_ns);
  /// Time at which update() will report the pending change, ns; nullopt when none is pending. Lets
  /// a caller sleep exactly until then.
  std::optional<std::int64_t> deadline_ns() const;
  /// The settled level.
  bool level() const { return settled_; }
  std::int64_t hold_ns() const { return hold_ns_; }

 private:
  std::int64_t hold_ns_;
  bool settled_;
  bool raw_;
  std::int64_t last_change_ns_ = 0;     // time of the last raw change
  std::optional<std::int64_t> last_t_ns_;  // last input time (monotonicity check)
  std::optional<std::int64_t> onset_ns_;   // first raw edge of the current burst
};

}  // namespace memsnav
