// make_control_panel: the "none" and "console" panels here, the GPIO panel in gpio_panel.cpp.
#include "memsnav/io/controls.hpp"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <ostream>
#include <iostream>
#include <thread>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/gpio_chip.hpp"
#include "slot_pacer.hpp"

namespace memsnav::io {

const char* button_name(Button b) {
  switch (b) {
    case Button::start: return "start";
    case Button::stop: return "stop";
    case Button::recalibrate: return "recalibrate";
  }
  return "?";
}

namespace {

// No buttons, no LEDs: poll never has anything, so it returns at once instead of sleeping.
class NonePanel final : public ControlPanel {
 public:
  std::optional<ButtonPress> poll(std::chrono::nanoseconds /*timeout*/) override { return std::nullopt; }
  void show(const run::LedPattern& /*leds*/) override {}
  std::string describe() const override { return "none"; }
  bool has_buttons() const override { return false; }
};

// The terminal settings to put back, also from an exit() that skips the panel's destructor.
struct SavedTerminal {
  std::mutex mu;
  int fd = -1;
  termios saved{};
};
SavedTerminal& saved_terminal() {
  static SavedTerminal s;
  return s;
}
void restore_terminal() {
  auto& s = saved_terminal();
  std::lock_guard lock(s.mu);
  if (s.fd >= 0) ::tcsetattr(s.fd, TCSANOW, &s.saved);
  s.fd = -1;
}

class ConsolePanel final : public ControlPanel {
 public:
  ConsolePanel(int fd, std::ostream& out) : fd_(fd), out_(out) {
    termios t{};
    if (::isatty(fd) && ::tcgetattr(fd, &t) == 0) {
      {
        auto& s = saved_terminal();
        std::lock_guard lock(s.mu);
        s.fd = fd;
        s.saved = t;
      }
      static const bool registered = [] { return std::atexit(restore_terminal) == 0; }();
      (void)registered;
      termios raw = t;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // keys at once, unechoed; ISIG kept (Ctrl-C)
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      raw_ = ::tcsetattr(fd, TCSANOW, &raw) == 0;
    }
  }
  ~ConsolePanel() override {
    if (raw_) restore_terminal();
  }
  ConsolePanel(const ConsolePanel&) = delete;
  ConsolePanel& operator=(const ConsolePanel&) = delete;

  std::optional<ButtonPress> poll(std::chrono::nanoseconds timeout) override {
    const std::int64_t deadline = devices::steady_now_ns() + timeout.count();
    for (;;) {
      if (auto p = next_key()) return p;
      const std::int64_t left = deadline - devices::steady_now_ns();
      if (eof_) {  // nothing more can come: wait out the timeout so callers do not spin
        if (left > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(left));
        return std::nullopt;
      }
      // A zero (or spent) timeout still reads the keys already typed: a recorder polls once per frame.
      pollfd p{fd_, POLLIN, 0};
      const int ms = left > 0 ? static_cast<int>((left + 999'999) / 1'000'000) : 0;
      const int r = ::poll(&p, 1, ms);
      if (r < 0 && errno != EINTR) throw InputError("<console>", 0, "", std::string("poll: ") + std::strerror(errno));
      if (r > 0) read_keys();
      else if (left <= 0) return std::nullopt;
    }
  }

  void show(const run::LedPattern& leds) override {
    if (shown_ && *shown_ == leds) return;
    shown_ = leds;
    out_ << "LEDs: red " << run::led_mode_name(leds.red) << ", blue " << run::led_mode_name(leds.blue)
         << ", yellow " << run::led_mode_name(leds.yellow) << '\n';
    out_.flush();
  }

  std::string describe() const override { return raw_ ? "console (keys s/x/r/q)" : "console (keys s/x/r/q, not a terminal)"; }

 private:
  void read_keys() {
    char buf[64];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n == 0) eof_ = true;
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return;
      eof_ = true;
      return;
    }
    const std::int64_t t = devices::steady_now_ns();
    for (ssize_t i = 0; i < n; ++i) {
      switch (buf[i]) {
        case 's': case 'S': pending_.push_back({Button::start, t}); break;
        case 'x': case 'X': case 'q': case 'Q': pending_.push_back({Button::stop, t}); break;
        case 'r': case 'R': pending_.push_back({Button::recalibrate, t}); break;
        default: break;
      }
    }
  }
  std::optional<ButtonPress> next_key() {
    if (pending_.empty()) return std::nullopt;
    const ButtonPress p = pending_.front();
    pending_.erase(pending_.begin());
    return p;
  }

  int fd_;
  std::ostream& out_;
  bool raw_ = false;
  bool eof_ = false;
  std::vector<ButtonPress> pending_;
  std::optional<run::LedPattern> shown_;
};

}  // namespace

std::unique_ptr<ControlPanel> make_console_panel(int input_fd, std::ostream& out) {
  return std::make_unique<ConsolePanel>(input_fd, out);
}

std::unique_ptr<ControlPanel> make_control_panel(const std::string& spec) {
  if (spec == "none" || spec.empty()) return std::make_unique<NonePanel>();
  if (spec == "console") return make_console_panel(STDIN_FILENO, std::cerr);
  if (spec.rfind("gpio:", 0) == 0) {
    const GpioPanelSpec g = parse_gpio_panel_spec(spec.substr(5));
    return make_gpio_panel(open_gpiod_chip(g.chip), g);
  }
  throw InputError(spec, 0, "", "unknown control panel (expected none, console or gpio:CHIP:start=LINE,...)");
}

}  // namespace memsnav::io
