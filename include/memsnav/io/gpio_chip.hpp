#pragma once
// The few GPIO operations the button/LED panel needs, behind an interface so that tests drive the panel
// with a fake chip: the real one is libgpiod v1 (Debian 12's 1.6 API) on /dev/gpiochipN.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/io/controls.hpp"

namespace memsnav::io {

enum class GpioBias { as_is, pull_up, pull_down, disable };

/// One edge on a requested input line. `active` is the line's logical level after the edge (with
/// active-low lines inverted by the chip, so true = button pressed).
struct GpioEdge {
  unsigned offset = 0;
  bool active = false;
  std::int64_t t_ns = 0;  ///< steady (CLOCK_MONOTONIC) time of the edge, ns
};

class GpioChip {
 public:
  virtual ~GpioChip() = default;
  /// Chip name as opened ("gpiochip0").
  virtual std::string name() const = 0;
  /// Offset of a line given by name (libgpiod line name, e.g. "GPIO17") or by decimal offset;
  /// nullopt when the chip has no such line.
  virtual std::optional<unsigned> find_line(const std::string& line) const = 0;
  /// Request a line as input with edge events on both edges. Throws InputError naming chip and line
  /// (busy, permission denied).
  virtual void request_input(unsigned offset, bool active_low, GpioBias bias) = 0;
  /// Request a line as output at `active` (logical level). Throws InputError like request_input.
  virtual void request_output(unsigned offset, bool active_low, bool active) = 0;
  /// Logical level of a requested line.
  virtual bool get(unsigned offset) = 0;
  /// Set a requested output line's logical level.
  virtual void set(unsigned offset, bool active) = 0;
  /// Wait at most `timeout` for edges on the requested inputs; the edges that arrived (empty on
  /// timeout). Throws InputError when the chip vanished.
  virtual std::vector<GpioEdge> wait_edges(std::chrono::nanoseconds timeout) = 0;
};

/// Open a chip through libgpiod: "gpiochip0", "0", "/dev/gpiochip0" or the chip label
/// (gpiod_chip_open_lookup). InputError naming the chip: none such, permission denied (group gpio).
std::unique_ptr<GpioChip> open_gpiod_chip(const std::string& chip);

/// The parts of a "gpio:CHIP:..." spec (see make_control_panel).
struct GpioPanelSpec {
  std::string chip;
  std::optional<std::string> start, stop, recalibrate;  ///< input line names/offsets
  std::optional<std::string> red, blue, yellow;         ///< output line names/offsets
  int debounce_ms = 30;
  bool active_low = true;       ///< buttons
  GpioBias bias = GpioBias::pull_up;
  bool leds_active_low = false;
};
/// Parse the part after "gpio:". InputError (file = the whole spec, field = the key) on a bad spec.
GpioPanelSpec parse_gpio_panel_spec(const std::string& rest);

/// The GPIO panel on an open chip. `now_ns` is the steady clock, ns (tests pass the fake chip's clock).
/// LEDs blink at 2 Hz (250 ms on, 250 ms off), toggled from poll() and show().
std::unique_ptr<ControlPanel> make_gpio_panel(std::unique_ptr<GpioChip> chip, const GpioPanelSpec& spec,
                                              std::function<std::int64_t()> now_ns = {});

}  // namespace memsnav::io
