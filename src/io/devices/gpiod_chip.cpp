// GpioChip on libgpiod v1 (Debian 12: 1.6). Line events arrive on one file descriptor per line; the
// panel waits on all of them with poll(2) and reads them with gpiod_line_event_read.
#include <fcntl.h>
#include <gpiod.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>

#include "memsnav/core/error.hpp"
#include "memsnav/io/gpio_chip.hpp"

namespace memsnav::io {

namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string errno_text(int e) {
  if (e == EACCES || e == EPERM) return "permission denied (add the user to group gpio, or a udev rule for /dev/gpiochip*)";
  if (e == EBUSY) return "line busy (requested by another program or a kernel driver)";
  return std::strerror(e);
}

// The character device a chip spec names (a path, gpiochipN or N); none for a label. libgpiod's lookup
// tries every form in turn and reports the last one's errno, so a chip the user may not open looked
// like a missing chip: this is asked again directly.
bool permission_denied_on(const std::string& spec) {
  std::string path;
  if (!spec.empty() && spec.front() == '/') path = spec;
  else if (!spec.empty() && spec.find_first_not_of("0123456789") == std::string::npos) path = "/dev/gpiochip" + spec;
  else if (spec.rfind("gpiochip", 0) == 0) path = "/dev/" + spec;
  else return false;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);
    return false;
  }
  return errno == EACCES || errno == EPERM;
}

class GpiodChip final : public GpioChip {
 public:
  explicit GpiodChip(const std::string& spec) : spec_(spec) {
    errno = 0;
    chip_ = ::gpiod_chip_open_lookup(spec.c_str());
    if (!chip_) {
      const int e = permission_denied_on(spec) ? EACCES : errno;
      const std::string why = (e == ENOENT || e == 0 || e == ENODEV || e == ENOTTY)
                                  ? "no such GPIO chip (see `gpiodetect`; /dev/gpiochip* missing)"
                                  : errno_text(e);
      throw InputError("gpio:" + spec, 0, "chip", "cannot open GPIO chip '" + spec + "': " + why);
    }
  }
  ~GpiodChip() override {
    for (auto& [o, l] : lines_) ::gpiod_line_release(l);
    ::gpiod_chip_close(chip_);
  }
  GpiodChip(const GpiodChip&) = delete;
  GpiodChip& operator=(const GpiodChip&) = delete;

  std::string name() const override { return ::gpiod_chip_name(chip_); }

  std::optional<unsigned> find_line(const std::string& line) const override {
    if (!line.empty() && line.find_first_not_of("0123456789") == std::string::npos && line.size() < 6) {
      const auto o = static_cast<unsigned>(std::stoul(line));
      if (o < ::gpiod_chip_num_lines(chip_)) return o;
      return std::nullopt;
    }
    gpiod_line* l = ::gpiod_chip_find_line(chip_, line.c_str());
    if (!l) return std::nullopt;
    return ::gpiod_line_offset(l);
  }

  void request_input(unsigned offset, bool active_low, GpioBias bias) override {
    int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (bias == GpioBias::pull_up) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
    if (bias == GpioBias::pull_down) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
    if (bias == GpioBias::disable) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
    request(offset, GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES, flags, 0);
  }
  void request_output(unsigned offset, bool active_low, bool active) override {
    request(offset, GPIOD_LINE_REQUEST_DIRECTION_OUTPUT, active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0,
            active ? 1 : 0);
  }
  bool get(unsigned offset) override {
    const int v = ::gpiod_line_get_value(line(offset));
    if (v < 0) fail(offset, "read", errno);
    return v == 1;
  }
  void set(unsigned offset, bool active) override {
    if (::gpiod_line_set_value(line(offset), active ? 1 : 0) < 0) fail(offset, "set", errno);
  }

  std::vector<GpioEdge> wait_edges(std::chrono::nanoseconds timeout) override {
    std::vector<pollfd> fds;
    std::vector<unsigned> offsets;
    for (const auto& [o, l] : lines_) {
      if (!::gpiod_line_is_requested(l) || ::gpiod_line_direction(l) != GPIOD_LINE_DIRECTION_INPUT) continue;
      fds.push_back({::gpiod_line_event_get_fd(l), POLLIN | POLLPRI, 0});
      offsets.push_back(o);
    }
    std::vector<GpioEdge> out;
    const int ms = static_cast<int>((timeout.count() + 999'999) / 1'000'000);
    if (fds.empty()) {
      ::poll(nullptr, 0, ms);
      return out;
    }
    const int r = ::poll(fds.data(), fds.size(), ms);
    if (r < 0) {
      if (errno == EINTR) return out;
      fail(offsets.front(), "wait for events on", errno);
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].revents & (POLLERR | POLLHUP | POLLNVAL)) fail(offsets[i], "watch", ENODEV);
      if (!(fds[i].revents & (POLLIN | POLLPRI))) continue;
      gpiod_line_event ev{};
      if (::gpiod_line_event_read(lines_.at(offsets[i]), &ev) < 0) fail(offsets[i], "read an event of", errno);
      // Event times are CLOCK_MONOTONIC since Linux 5.7 (older kernels: CLOCK_REALTIME; then use now).
      const std::int64_t now = monotonic_ns();
      std::int64_t t = std::int64_t{ev.ts.tv_sec} * 1'000'000'000 + ev.ts.tv_nsec;
      if (t > now || now - t > 10'000'000'000) t = now;
      out.push_back({offsets[i], ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE, t});
    }
    return out;
  }

 private:
  gpiod_line* line(unsigned offset) {
    const auto it = lines_.find(offset);
    if (it == lines_.end()) throw std::logic_error("GPIO line " + std::to_string(offset) + " not requested");
    return it->second;
  }
  void request(unsigned offset, int type, int flags, int value) {
    gpiod_line* l = ::gpiod_chip_get_line(chip_, offset);
    if (!l) fail(offset, "get", errno);
    const gpiod_line_request_config cfg{"memsnav", type, flags};
    if (::gpiod_line_request(l, &cfg, value) < 0) fail(offset, "request", errno);
    lines_[offset] = l;
  }
  [[noreturn]] void fail(unsigned offset, const std::string& what, int e) const {
    const std::string why = e == ENODEV ? "the GPIO chip vanished" : errno_text(e);
    throw InputError("gpio:" + spec_, 0, "line " + std::to_string(offset),
                     "cannot " + what + " line " + std::to_string(offset) + " of " + spec_ + ": " + why);
  }

  std::string spec_;
  gpiod_chip* chip_ = nullptr;
  std::map<unsigned, gpiod_line*> lines_;
};

}  // namespace

std::unique_ptr<GpioChip> open_gpiod_chip(const std::string& chip) { return std::make_unique<GpiodChip>(chip); }

}  // namespace memsnav::io
