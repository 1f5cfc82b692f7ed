// The control panels: spec parsing, the console panel on a pipe, the GPIO panel on a fake chip
// (debounced buttons, LED outputs, 2 Hz blinking), and libgpiod's clear error for a missing chip.
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <map>
#include <sstream>

#include "expect_error.hpp"
#include "memsnav/io/controls.hpp"
#include "memsnav/io/gpio_chip.hpp"

namespace memsnav::io {
namespace {

using namespace std::chrono_literals;
constexpr std::int64_t kMs = 1'000'000;

// A chip whose lines are named "GPIO<n>", with a scripted edge queue and a fake clock that
// wait_edges() advances (to the next scripted edge or by the whole timeout).
struct FakeChipState {
  std::int64_t now = 1'000 * kMs;
  std::vector<GpioEdge> script;  // future edges, in time order
  std::map<unsigned, bool> level;
  std::map<unsigned, bool> input_active_low;
  std::map<unsigned, GpioBias> bias;
  std::map<unsigned, bool> outputs;
  std::vector<std::pair<std::int64_t, std::pair<unsigned, bool>>> writes;  // (time, (line, active))
  bool vanished = false;
};

class FakeChip final : public GpioChip {
 public:
  explicit FakeChip(FakeChipState& s) : s_(s) {}
  std::string name() const override { return "fakechip0"; }
  std::optional<unsigned> find_line(const std::string& line) const override {
    std::string digits = line.rfind("GPIO", 0) == 0 ? line.substr(4) : line;
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const unsigned o = static_cast<unsigned>(std::stoul(digits));
    return o < 32 ? std::optional<unsigned>(o) : std::nullopt;
  }
  void request_input(unsigned o, bool active_low, GpioBias b) override {
    s_.input_active_low[o] = active_low;
    s_.bias[o] = b;
    s_.level.emplace(o, false);
  }
  void request_output(unsigned o, bool /*active_low*/, bool active) override { s_.outputs[o] = active; }
  bool get(unsigned o) override { return s_.level[o]; }
  void set(unsigned o, bool active) override {
    if (s_.outputs[o] != active) s_.writes.push_back({s_.now, {o, active}});
    s_.outputs[o] = active;
  }
  std::vector<GpioEdge> wait_edges(std::chrono::nanoseconds timeout) override {
    if (s_.vanished) throw InputError("gpio:fakechip0", 0, "", "the GPIO chip vanished");
    const std::int64_t until = s_.now + timeout.count();
    std::vector<GpioEdge> out;
    if (!s_.script.empty() && s_.script.front().t_ns <= until) {
      s_.now = std::max(s_.now, s_.script.front().t_ns);
      while (!s_.script.empty() && s_.script.front().t_ns <= s_.now) {
        out.push_back(s_.script.front());
        s_.level[out.back().offset] = out.back().active;
        s_.script.erase(s_.script.begin());
      }
      return out;
    }
    s_.now = until;
    return out;
  }

 private:
  FakeChipState& s_;
};

std::unique_ptr<ControlPanel> fake_panel(FakeChipState& s, const std::string& rest) {
  return make_gpio_panel(std::make_unique<FakeChip>(s), parse_gpio_panel_spec(rest), [&s] { return s.now; });
}

TEST(GpioPanelSpec, ParsesLinesAndOptions) {
  const auto g = parse_gpio_panel_spec("gpiochip0:start=17,stop=GPIO27,recalibrate=22,red=5,blue=6,yellow=13,"
                                       "debounce_ms=15,active_low=0,bias=pull-down,leds_active_low=1");
  EXPECT_EQ(g.chip, "gpiochip0");
  EXPECT_EQ(g.start.value(), "17");
  EXPECT_EQ(g.stop.value(), "GPIO27");
  EXPECT_EQ(g.yellow.value(), "13");
  EXPECT_EQ(g.debounce_ms, 15);
  EXPECT_FALSE(g.active_low);
  EXPECT_EQ(g.bias, GpioBias::pull_down);
  EXPECT_TRUE(g.leds_active_low);
  const auto d = parse_gpio_panel_spec("gpiochip1:start=4");
  EXPECT_EQ(d.debounce_ms, 30);
  EXPECT_TRUE(d.active_low);
  EXPECT_EQ(d.bias, GpioBias::pull_up);
}

TEST(GpioPanelSpec, BadSpecsNameTheKey) {
  EXPECT_EQ(test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start=17,start2=3"); }).field(), "start2");
  EXPECT_EQ(test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start=17,stop=17"); }).field(), "stop");
  EXPECT_EQ(test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start=4,debounce_ms=5000"); }).field(),
            "debounce_ms");
  EXPECT_EQ(test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start=4,bias=up"); }).field(), "bias");
  EXPECT_EQ(test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start=4,active_low=maybe"); }).field(),
            "active_low");
  const auto e = test::catch_input([] { parse_gpio_panel_spec("gpiochip0"); });
  EXPECT_EQ(e.file(), "gpio:gpiochip0");
  EXPECT_NE(std::string(e.what()).find("gpio:CHIP:"), std::string::npos);
  test::catch_input([] { parse_gpio_panel_spec("gpiochip0:"); });
  test::catch_input([] { parse_gpio_panel_spec("gpiochip0:start"); });
}

TEST(GpioPanel, RequestsButtonsWithPullUpAndActiveLow) {
  FakeChipState s;
  auto p = fake_panel(s, "fakechip0:start=GPIO17,stop=27,recalibrate=22,red=5,blue=6,yellow=13");
  EXPECT_TRUE(s.input_active_low.at(17));
  EXPECT_EQ(s.bias.at(27), GpioBias::pull_up);
  EXPECT_EQ(s.outputs.size(), 3U);
  EXPECT_EQ(p->describe(), "gpio fakechip0 start=GPIO17 stop=27 recalibrate=22 red=5 blue=6 yellow=13 debounce 30 ms");
  EXPECT_TRUE(p->has_buttons());
}

TEST(GpioPanel, UnknownLineNamesTheKeyAndLine) {
  FakeChipState s;
  const auto e = test::catch_input([&] { fake_panel(s, "fakechip0:start=17,stop=SPI_MOSI"); });
  EXPECT_EQ(e.field(), "stop");
  EXPECT_NE(std::string(e.what()).find("no line 'SPI_MOSI'"), std::string::npos);
}

TEST(GpioPanel, BouncyPressIsOnePressAtItsFirstEdge) {
  FakeChipState s;
  auto p = fake_panel(s, "fakechip0:start=17,stop=27,debounce_ms=20");
  const std::int64_t t0 = s.now + 100 * kMs;
  s.script = {{17, true, t0}, {17, false, t0 + 1 * kMs}, {17, true, t0 + 2 * kMs}, {17, false, t0 + 3 * kMs},
              {17, true, t0 + 4 * kMs},
              // release with bounce, then a stop press
              {17, false, t0 + 300 * kMs}, {17, true, t0 + 301 * kMs}, {17, false, t0 + 302 * kMs},
              {27, true, t0 + 500 * kMs}};
  const auto a = p->poll(2s);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->button, Button::start);
  EXPECT_EQ(a->t_ns, t0);
  EXPECT_EQ(s.now, t0 + 24 * kMs);  // returned as soon as the level had been stable for 20 ms
  const auto b = p->poll(2s);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->button, Button::stop);  // the release of start is no press
  EXPECT_EQ(b->t_ns, t0 + 500 * kMs);
  const std::int64_t before = s.now;
  EXPECT_FALSE(p->poll(300ms));
  EXPECT_EQ(s.now, before + 300 * kMs);
}

TEST(GpioPanel, GlitchShorterThanDebounceIsNoPress) {
  FakeChipState s;
  auto p = fake_panel(s, "fakechip0:start=17,debounce_ms=10");
  s.script = {{17, true, s.now + 5 * kMs}, {17, false, s.now + 8 * kMs}};
  EXPECT_FALSE(p->poll(1s));
}

TEST(GpioPanel, ButtonHeldAtStartIsNoPressUntilPressedAgain) {
  FakeChipState s;
  s.level[17] = true;  // held down when the panel opens
  auto p = fake_panel(s, "fakechip0:start=17,debounce_ms=10");
  s.script = {{17, false, s.now + 50 * kMs}, {17, true, s.now + 200 * kMs}};
  const std::int64_t t_press = s.now + 200 * kMs;
  const auto a = p->poll(1s);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->t_ns, t_press);
}

TEST(GpioPanel, LedsFollowPatternAndBlinkAtTwoHertz) {
  FakeChipState s;
  auto p = fake_panel(s, "fakechip0:start=17,red=5,blue=6,yellow=13");
  p->show(run::led_pattern(run::State::Communicating));  // red on
  EXPECT_TRUE(s.outputs.at(5));
  EXPECT_FALSE(s.outputs.at(6));
  EXPECT_FALSE(s.outputs.at(13));
  s.writes.clear();
  p->show(run::led_pattern(run::State::Gathering));  // blue blinking
  EXPECT_FALSE(s.outputs.at(5));
  EXPECT_TRUE(s.outputs.at(6));
  const std::int64_t t_show = s.now;
  s.writes.clear();
  EXPECT_FALSE(p->poll(2s));
  // 2 s of blinking: toggles of the blue line every 250 ms, nothing else.
  ASSERT_EQ(s.writes.size(), 8U);
  for (std::size_t i = 0; i < s.writes.size(); ++i) {
    EXPECT_EQ(s.writes[i].first, t_show + static_cast<std::int64_t>(i + 1) * 250 * kMs);
    EXPECT_EQ(s.writes[i].second.first, 6U);
    EXPECT_EQ(s.writes[i].second.second, i % 2 == 1);
  }
  p->show(run::led_pattern(run::State::Done));
  EXPECT_FALSE(s.outputs.at(6));
  s.writes.clear();
  EXPECT_FALSE(p->poll(1s));
  EXPECT_TRUE(s.writes.empty());
  p->show(run::led_pattern(run::State::Communicating));
  EXPECT_TRUE(s.outputs.at(5));
  p.reset();  // the panel goes: LEDs off
  EXPECT_FALSE(s.outputs.at(5));
}

TEST(GpioPanel, ChipVanishingIsAnInputError) {
  FakeChipState s;
  auto p = fake_panel(s, "fakechip0:start=17");
  s.vanished = true;
  const auto e = test::catch_input([&] { p->poll(100ms); });
  EXPECT_NE(std::string(e.what()).find("vanished"), std::string::npos);
}

TEST(GpioPanel, MissingChipThroughLibgpiodNamesTheChip) {
  const auto e = test::catch_input([] { make_control_panel("gpio:gpiochip97:start=17,stop=27"); });
  EXPECT_EQ(e.file(), "gpio:gpiochip97");
  EXPECT_EQ(e.field(), "chip");
  EXPECT_NE(std::string(e.what()).find("cannot open GPIO chip 'gpiochip97'"), std::string::npos);
}

TEST(ControlPanel, NoneHasNoButtonsAndReturnsAtOnce) {
  auto p = make_control_panel("none");
  EXPECT_FALSE(p->has_buttons());
  EXPECT_EQ(p->describe(), "none");
  EXPECT_FALSE(p->poll(10s));  // would hang the test if it waited
  p->show(run::led_pattern(run::State::Gathering));
}

TEST(ControlPanel, UnknownSpecIsAnInputError) {
  const auto e = test::catch_input([] { make_control_panel("buttons"); });
  EXPECT_EQ(e.file(), "buttons");
}

TEST(ConsolePanel, KeysFromAPipeBecomePressesAndLedChangesArePrinted) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::ostringstream out;
  {
    auto p = make_console_panel(fds[0], out);
    EXPECT_NE(p->describe().find("not a terminal"), std::string::npos);
    EXPECT_FALSE(p->poll(20ms));
    ASSERT_EQ(::write(fds[1], "s?rxq", 5), 5);
    const Button want[] = {Button::start, Button::recalibrate, Button::stop, Button::stop};
    for (const Button b : want) {
      const auto k = p->poll(1s);
      ASSERT_TRUE(k);
      EXPECT_EQ(k->button, b);
    }
    EXPECT_FALSE(p->poll(20ms));
    p->show(run::led_pattern(run::State::Communicating));
    p->show(run::led_pattern(run::State::Communicating));  // unchanged: printed once
    p->show(run::led_pattern(run::State::Gathering));
    ::close(fds[1]);
    EXPECT_FALSE(p->poll(20ms));  // end of input: waits, no press
  }
  ::close(fds[0]);
  EXPECT_EQ(out.str(),
            "LEDs: red on, blue off, yellow off\n"
            "LEDs: red off, blue blinking, yellow off\n");
}

TEST(ConsolePanel, TerminalIsRawWhileThePanelLivesAndRestoredAfter) {
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  termios before{};
  ASSERT_EQ(::tcgetattr(slave, &before), 0);
  ASSERT_TRUE(before.c_lflag & ICANON);
  std::ostringstream out;
  {
    auto p = make_console_panel(slave, out);
    EXPECT_EQ(p->describe(), "console (keys s/x/r/q)");
    termios raw{};
    ASSERT_EQ(::tcgetattr(slave, &raw), 0);
    EXPECT_FALSE(raw.c_lflag & ICANON);  // a key counts without Enter
    EXPECT_FALSE(raw.c_lflag & ECHO);
    EXPECT_TRUE(raw.c_lflag & ISIG);     // Ctrl-C still stops the recorder
    ASSERT_EQ(::write(master, "r", 1), 1);  // one key, no newline
    const auto k = p->poll(1s);
    ASSERT_TRUE(k);
    EXPECT_EQ(k->button, Button::recalibrate);
  }
  termios after{};
  ASSERT_EQ(::tcgetattr(slave, &after), 0);
  EXPECT_EQ(after.c_lflag, before.c_lflag);
  ::close(slave);
  ::close(master);
}

}  // namespace
}  // namespace memsnav::io
