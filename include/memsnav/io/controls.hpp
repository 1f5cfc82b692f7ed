#pragma once
// The unit's controls (report 5.1): Start, Stop and Recalibrate inputs and the three notification LEDs.
// One interface, three implementations: GPIO lines through libgpiod (lines named in the config), the
// console (keys s / x / r on a terminal, LED states printed), and a scripted panel for tests and replay
// runs. The run flow (run::RunFlow) knows nothing of them: the app layer polls the panel and shows
// run::led_pattern(state) on it.
#include <chrono>
#include <cstdint>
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
};

/// A panel from a spec: "console", "none" (no buttons: Start is implicit), or
/// "gpio:CHIP:start=LINE,stop=LINE,recalibrate=LINE,red=LINE,blue=LINE,yellow=LINE[,debounce_ms=N]"
/// (LINE: offset or line name). InputError naming the spec for a bad spec, a missing chip or line,
/// or permission denied.
std::unique_ptr<ControlPanel> make_control_panel(const std::string& spec);

}  // namespace memsnav::io
