#pragma once
// The unit's controls (report 5.1): Start, Stop and Recalibrate inputs and the three notification LEDs.
// One interface, three implementations: GPIO lines through libgpiod (lines named in the config), the
// console (keys s / x / r on a terminal, LED states printed), and a scripted panel for tests and replay
// runs. The run flow (run::RunFlow) knows nothing of them: the app layer polls the panel and shows
// run::led_pattern(state) on it.
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "memsnav/run/run_flow.hpp"

namespace memsnav::io {

enum class Button { start, stop, recalibrate };
/// "start", "stop", "recalibrate".
const char* button_name(Button b);

struct ButtonPress {
  Button button = Button::start;
  std::int64_t t_ns = 0;  ///< monotonic time of the (debounced) press, ns
};

class ControlPanel {
 public:
  virtual ~ControlPanel() = default;
  /// Wait at most `timeout` for a debounced button press; nullopt on timeout.
  virtual std::optional<ButtonPress> poll(std::chrono::nanoseconds timeout) = 0;
  /// Show an LED pattern (blinking is the implementation's job: GPIO toggles at ~2 Hz).
  virtual void show(const run::LedPattern& leds) = 0;
  /// Short description ("gpio gpiochip0 start=17 stop=27 ...", "console", "scripted").
  virtual std::string describe() const = 0;
  /// False for the "none" panel: nothing can be pressed, so Start is implicit.
  virtual bool has_buttons() const { return true; }
};

/// A panel from a spec: "console", "none" (no buttons: Start is implicit), or
/// "gpio:CHIP:start=LINE,stop=LINE,recalibrate=LINE,red=LINE,blue=LINE,yellow=LINE[,debounce_ms=N]"
/// (LINE: offset or line name). InputError naming the spec for a bad spec, a missing chip or line,
/// or permission denied.
/// Optional: ",debounce_ms=N" (0..1000, default 30), ",active_low=0|1" (buttons; default 1: a button
/// pulls its line to ground against a pull-up), ",bias=pull-up|pull-down|disable|as-is" (buttons; default
/// pull-up), ",leds_active_low=0|1" (default 0: LED from the line through a resistor to ground).
/// "console" reads keys from stdin (raw mode on a terminal, restored when the panel goes) and prints LED
/// changes to stderr, so stdout stays the recorder's.
std::unique_ptr<ControlPanel> make_control_panel(const std::string& spec);

/// The console panel on any input descriptor and output stream (tests: a pipe and a string stream).
/// Keys: s = start, x = stop, r = recalibrate, q = stop (quit); others ignored. When `input_fd` is a
/// terminal it is put in non-canonical, no-echo mode (Ctrl-C still signals) until the panel is destroyed.
std::unique_ptr<ControlPanel> make_console_panel(int input_fd, std::ostream& out);

}  // namespace memsnav::io
