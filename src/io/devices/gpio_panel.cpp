// The GPIO button/LED panel (report 5.1) on a GpioChip: debounced buttons, LEDs with 2 Hz blinking.
#include <algorithm>
#include <array>
#include <stdexcept>
#include <set>
#include <utility>

#include "device_spec.hpp"
#include "memsnav/core/debounce.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/gpio_chip.hpp"
#include "slot_pacer.hpp"

namespace memsnav::io {

namespace {
constexpr std::int64_t kBlinkHalfPeriodNs = 250'000'000;  // 2 Hz: 250 ms on, 250 ms off

GpioBias parse_bias(const std::string& v, const std::string& where) {
  if (v == "pull-up") return GpioBias::pull_up;
  if (v == "pull-down") return GpioBias::pull_down;
  if (v == "disable") return GpioBias::disable;
  if (v == "as-is") return GpioBias::as_is;
  throw InputError(where, 0, "bias", "expected pull-up, pull-down, disable or as-is, got '" + v + "'");
}
}  // namespace

GpioPanelSpec parse_gpio_panel_spec(const std::string& rest) {
  const std::string where = "gpio:" + rest;
  const auto colon = rest.find(':');
  if (colon == std::string::npos || colon == 0)
    throw InputError(where, 0, "", "expected gpio:CHIP:start=LINE,stop=LINE,... (e.g. gpio:gpiochip0:start=17,stop=27)");
  GpioPanelSpec s;
  s.chip = rest.substr(0, colon);
  std::set<std::string> lines;
  for (const auto& [k, v] : devices::split_options(rest.substr(colon + 1), where)) {
    std::optional<std::string>* line = nullptr;
    if (k == "start") line = &s.start;
    else if (k == "stop") line = &s.stop;
    else if (k == "recalibrate") line = &s.recalibrate;
    else if (k == "red") line = &s.red;
    else if (k == "blue") line = &s.blue;
    else if (k == "yellow") line = &s.yellow;
    if (line) {
      if (v.empty()) throw InputError(where, 0, k, "empty line name");
      if (!lines.insert(v).second) throw InputError(where, 0, k, "line '" + v + "' is used twice");
      *line = v;
    } else if (k == "debounce_ms") {
      const long long ms = parse_integer(v, where, 0, k);
      if (ms < 0 || ms > 1000) throw InputError(where, 0, k, "must be 0..1000 ms");
      s.debounce_ms = static_cast<int>(ms);
    } else if (k == "active_low") {
      s.active_low = devices::parse_bool(v, where, k);
    } else if (k == "leds_active_low") {
      s.leds_active_low = devices::parse_bool(v, where, k);
    } else if (k == "bias") {
      s.bias = parse_bias(v, where);
    } else {
      throw InputError(where, 0, k,
                       "unknown key (start, stop, recalibrate, red, blue, yellow, debounce_ms, active_low, bias, "
                       "leds_active_low)");
    }
  }
  if (!s.start && !s.stop && !s.recalibrate && !s.red && !s.blue && !s.yellow)
    throw InputError(where, 0, "", "no lines given (start=LINE, stop=LINE, recalibrate=LINE, red=LINE, ...)");
  return s;
}

namespace {

class GpioPanel final : public ControlPanel {
 public:
  GpioPanel(std::unique_ptr<GpioChip> chip, const GpioPanelSpec& spec, std::function<std::int64_t()> now)
      : chip_(std::move(chip)), now_(now ? std::move(now) : std::function<std::int64_t()>(devices::steady_now_ns)) {
    const std::string where = "gpio:" + spec.chip;
    const auto offset = [&](const std::string& key, const std::string& line) {
      const auto o = chip_->find_line(line);
      if (!o) throw InputError(where, 0, key, "chip " + chip_->name() + " has no line '" + line + "'");
      return *o;
    };
    const std::array<std::pair<Button, const std::optional<std::string>*>, 3> buttons{
        {{Button::start, &spec.start}, {Button::stop, &spec.stop}, {Button::recalibrate, &spec.recalibrate}}};
    describe_ = "gpio " + chip_->name();
    for (const auto& [b, line] : buttons) {
      if (!*line) continue;
      const unsigned o = offset(button_name(b), **line);
      chip_->request_input(o, spec.active_low, spec.bias);
      const std::int64_t hold = std::int64_t{spec.debounce_ms} * 1'000'000;
      inputs_.push_back({b, o, Debouncer(hold, chip_->get(o))});
      describe_ += std::string(" ") + button_name(b) + "=" + **line;
    }
    const std::array<std::pair<const char*, const std::optional<std::string>*>, 3> leds{
        {{"red", &spec.red}, {"blue", &spec.blue}, {"yellow", &spec.yellow}}};
    for (std::size_t i = 0; i < leds.size(); ++i) {
      if (!*leds[i].second) continue;
      const unsigned o = offset(leds[i].first, **leds[i].second);
      chip_->request_output(o, spec.leds_active_low, false);
      led_line_[i] = o;
      describe_ += std::string(" ") + leds[i].first + "=" + **leds[i].second;
    }
    describe_ += " debounce " + std::to_string(spec.debounce_ms) + " ms";
  }

  // LEDs go dark when the program lets the lines go (a released output line keeps its last level).
  ~GpioPanel() override {
    for (const auto& o : led_line_) {
      if (!o) continue;
      try {
        chip_->set(*o, false);
      } catch (const std::exception&) {  // the chip vanished: nothing left to switch off
      }
    }
  }
  GpioPanel(const GpioPanel&) = delete;
  GpioPanel& operator=(const GpioPanel&) = delete;

  std::optional<ButtonPress> poll(std::chrono::nanoseconds timeout) override {
    const std::int64_t deadline = now_() + timeout.count();
    for (;;) {
      const std::int64_t now = now_();
      refresh_leds(now);
      if (auto p = settled(now)) return p;
      if (now >= deadline) return std::nullopt;
      // Sleep until the first of: the caller's deadline, a debouncer settling, the next blink toggle.
      std::int64_t wake = deadline;
      for (const auto& in : inputs_)
        if (const auto d = in.debouncer.deadline_ns()) wake = std::min(wake, *d);
      if (blinking()) wake = std::min(wake, next_toggle_ns_);
      const auto edges = chip_->wait_edges(std::chrono::nanoseconds(std::max<std::int64_t>(wake - now, 0)));
      for (const auto& e : edges) {
        for (auto& in : inputs_) {
          if (in.offset != e.offset) continue;
          in.last_t_ns = std::max(e.t_ns, in.last_t_ns);  // edge times from the chip never go back
          in.debouncer.input(in.last_t_ns, e.active);
        }
      }
    }
  }

  void show(const run::LedPattern& leds) override {
    if (pattern_ == leds) return;
    pattern_ = leds;
    const std::int64_t now = now_();
    blink_on_ = true;  // a new pattern starts with blinking LEDs lit, so a change is seen at once
    next_toggle_ns_ = now + kBlinkHalfPeriodNs;
    write_leds();
  }

  std::string describe() const override { return describe_; }

 private:
  struct Input {
    Button button;
    unsigned offset;
    Debouncer debouncer;
    std::int64_t last_t_ns = 0;
  };

  std::optional<ButtonPress> settled(std::int64_t now) {
    for (auto& in : inputs_) {
      if (const auto e = in.debouncer.update(now); e && e->level) return ButtonPress{in.button, e->t_ns};
    }
    return std::nullopt;
  }
  bool blinking() const {
    return pattern_.red == run::LedMode::blinking || pattern_.blue == run::LedMode::blinking ||
           pattern_.yellow == run::LedMode::blinking;
  }
  void refresh_leds(std::int64_t now) {
    if (!blinking() || now < next_toggle_ns_) return;
    // Keep the phase on the 250 ms grid even when poll() was not called for a while.
    const std::int64_t steps = (now - next_toggle_ns_) / kBlinkHalfPeriodNs + 1;
    if (steps % 2 == 1) blink_on_ = !blink_on_;
    next_toggle_ns_ += steps * kBlinkHalfPeriodNs;
    write_leds();
  }
  void write_leds() {
    const std::array<run::LedMode, 3> modes{pattern_.red, pattern_.blue, pattern_.yellow};
    for (std::size_t i = 0; i < 3; ++i) {
      if (!led_line_[i]) continue;
      const bool on = modes[i] == run::LedMode::on || (modes[i] == run::LedMode::blinking && blink_on_);
      chip_->set(*led_line_[i], on);
    }
  }

  std::unique_ptr<GpioChip> chip_;
  std::function<std::int64_t()> now_;
  std::vector<Input> inputs_;
  std::array<std::optional<unsigned>, 3> led_line_{};
  run::LedPattern pattern_{};
  bool blink_on_ = true;
  std::int64_t next_toggle_ns_ = 0;
  std::string describe_;
};

}  // namespace

std::unique_ptr<ControlPanel> make_gpio_panel(std::unique_ptr<GpioChip> chip, const GpioPanelSpec& spec,
                                              std::function<std::int64_t()> now_ns) {
  if (!chip) throw std::invalid_argument("make_gpio_panel: no chip");
  return std::make_unique<GpioPanel>(std::move(chip), spec, std::move(now_ns));
}

}  // namespace memsnav::io
