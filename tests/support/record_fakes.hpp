#pragma once
// Fakes for recording tests: a RecordingSink that keeps frames in memory and a ControlPanel that
// presses scripted buttons at given poll() calls and remembers the LED patterns shown.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "memsnav/io/controls.hpp"
#include "memsnav/io/sink.hpp"

namespace memsnav::test {

class MemorySink : public io::RecordingSink {
 public:
  void open(const Layout& l, const RecordingInfo& i) override {
    if (opened) throw std::logic_error("opened twice");
    opened = true;
    layout = l;
    info = i;
  }
  void write(const Frame& f) override {
    if (!opened) throw std::logic_error("write before open");
    if (!frames_.empty() && f.t_ns <= frames_.back().t_ns) throw std::invalid_argument("time not increasing");
    frames_.push_back(f);
  }
  void close() override { closed = true; }
  void abort() override { aborted = true; }
  std::size_t frames() const override { return frames_.size(); }
  std::filesystem::path path() const override { return "memory"; }
  const std::vector<Frame>& written() const { return frames_; }

  bool opened = false, closed = false, aborted = false;
  Layout layout;
  RecordingInfo info;

 private:
  std::vector<Frame> frames_;
};

/// Presses `button` when poll() is called for the `at_call`-th time (0-based).
struct ScriptedPress {
  std::size_t at_call = 0;
  io::Button button = io::Button::start;
};

class ScriptedPanel : public io::ControlPanel {
 public:
  explicit ScriptedPanel(std::vector<ScriptedPress> script) {
    for (const auto& p : script) script_[p.at_call] = p.button;
  }
  std::optional<io::ButtonPress> poll(std::chrono::nanoseconds) override {
    const std::size_t k = calls_++;
    const auto it = script_.find(k);
    if (it == script_.end()) return std::nullopt;
    return io::ButtonPress{it->second, static_cast<std::int64_t>(k)};
  }
  void show(const run::LedPattern& leds) override { shown.push_back(leds); }
  std::string describe() const override { return "scripted"; }
  std::size_t calls() const { return calls_; }

  std::vector<run::LedPattern> shown;

 private:
  std::map<std::size_t, io::Button> script_;
  std::size_t calls_ = 0;
};

}  // namespace memsnav::test
