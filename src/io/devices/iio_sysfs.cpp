// The IIO device through the kernel's own ABI, rooted at a directory: ROOT/sys/bus/iio/devices/<dev>/
// (scan_elements, buffer, sampling_frequency) and ROOT/dev/<dev> (the buffer's data). With root=/
// this is the kernel itself; tests lay out the same tree with a data file.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "iio_backend.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace fs = std::filesystem;

namespace devices {

std::string iio_channel_type(const std::string& id) {
  std::size_t n = 0;
  while (n < id.size() && id[n] >= 'a' && id[n] <= 'z') ++n;
  return id.substr(0, n);
}

namespace {

// sysfs attributes are read and written with one system call each, as the kernel expects.
std::optional<std::string> read_text(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  if (n < 0) return std::nullopt;
  std::string s(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// errno of a failed write, 0 on success.
int write_text(const fs::path& p, const std::string& value) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) return errno;
  const std::string line = value + "\n";
  const ssize_t n = ::write(fd, line.data(), line.size());
  const int e = n == static_cast<ssize_t>(line.size()) ? 0 : (n < 0 ? errno : EIO);
  ::close(fd);
  return e;
}

std::optional<double> read_number(const fs::path& p, const std::string& where) {
  const auto t = read_text(p);
  if (!t) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(*t, &used);
    if (used == t->size()) return v;
  } catch (const std::exception&) {
  }
  throw InputError(p.string(), 0, "", where + ": not a number: '" + *t + "'");
}

fs::path devices_dir(const std::string& root) { return fs::path(root) / "sys/bus/iio/devices"; }

// The iio:deviceN folder matching DEVICE (id, number or name).
fs::path find_device(const std::string& root, const std::string& device) {
  const fs::path base = devices_dir(root);
  std::error_code ec;
  if (!fs::is_directory(base, ec))
    throw InputError("iio:" + device, 0, "device", "no IIO devices: " + base.string() + " does not exist");
  std::vector<std::string> seen;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(base, ec)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  const bool number = !device.empty() && device.find_first_not_of("0123456789") == std::string::npos;
  for (const auto& p : entries) {
    const std::string id = p.filename().string();
    if (id.rfind("iio:device", 0) != 0) continue;
    const std::string name = read_text(p / "name").value_or("");
    seen.push_back(id + (name.empty() ? "" : " (" + name + ")"));
    if (id == device || (number && id == "iio:device" + device) || (!name.empty() && name == device)) return p;
  }
  std::string list;
  for (const auto& s : seen) list += (list.empty() ? "" : ", ") + s;
  throw InputError("iio:" + device, 0, "device",
                   "no IIO device '" + device + "' under " + base.string() +
                       (list.empty() ? " (no devices)" : " (devices: " + list + ")"));
}

std::string errno_why(int e) {
  if (e == EACCES || e == EPERM) return "permission denied (add the user to group iio, or a udev rule)";
  if (e == EBUSY) return "device busy (its buffer is in use by another program)";
  return std::strerror(e);
}

class SysfsBackend final : public IioBackend {
 public:
  SysfsBackend(const std::string& root, const std::string& device) : root_(root) {
    dir_ = find_device(root, device);
    where_ = "iio:" + device;
    desc_ = describe(dir_);
  }
  ~SysfsBackend() override {
    if (fd_ >= 0) ::close(fd_);
    if (started_) write_text(dir_ / "buffer/enable", "0");
  }
  SysfsBackend(const SysfsBackend&) = delete;
  SysfsBackend& operator=(const SysfsBackend&) = delete;

  const IioDeviceDesc& desc() const override { return desc_; }

  void start(const std::vector<std::size_t>& enabled, std::optional<double> rate_hz, const std::string& trigger,
             std::size_t buffer) override {
    write(dir_ / "buffer/enable", "0", false);  // a buffer left running by a crashed reader
    for (std::size_t i = 0; i < desc_.channels.size(); ++i) {
      const bool on = std::find(enabled.begin(), enabled.end(), i) != enabled.end();
      write(dir_ / "scan_elements" / ("in_" + desc_.channels[i].id + "_en"), on ? "1" : "0", true);
      if (on) types_.push_back(desc_.channels[i].type);
    }
    offsets_ = iio_scan_offsets(types_, scan_bytes_);
    if (rate_hz) {
      if (!fs::exists(dir_ / "sampling_frequency"))
        throw InputError(where_, 0, "rate", desc_.id + " has no sampling_frequency to set");
      std::ostringstream r;
      r << *rate_hz;
      write(dir_ / "sampling_frequency", r.str(), true);
    }
    if (!trigger.empty()) {
      if (!fs::exists(dir_ / "trigger/current_trigger"))
        throw InputError(where_, 0, "trigger", desc_.id + " takes no trigger (no trigger/current_trigger)");
      write(dir_ / "trigger/current_trigger", trigger, true);
    }
    if (fs::exists(dir_ / "current_timestamp_clock")) write(dir_ / "current_timestamp_clock", "monotonic", false);
    write(dir_ / "buffer/length", std::to_string(buffer), true);
    write(dir_ / "buffer/enable", "1", true);
    started_ = true;
    const fs::path data = fs::path(root_) / "dev" / desc_.id;
    fd_ = ::open(data.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      throw InputError(data.string(), 0, "", "cannot open the buffer of " + desc_.id + ": " +
                                                 (e == ENOENT ? "no such character device" : errno_why(e)));
    }
  }

  std::optional<double> sampling_frequency() const override {
    return read_number(dir_ / "sampling_frequency", desc_.id + " sampling_frequency");
  }

  bool read(std::chrono::nanoseconds timeout, std::vector<std::int64_t>& values) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(left.count(), 0)));
      if (r < 0 && errno != EINTR) fail(errno);
      if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN)) fail(ENODEV);
      if (r > 0 && (p.revents & POLLIN)) {
        std::uint8_t buf[4096];
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n < 0 && errno != EAGAIN && errno != EINTR) fail(errno);
        if (n > 0) {
          pending_.insert(pending_.end(), buf, buf + n);
          if (decode(values)) return true;
          continue;
        }
        // n == 0: the end of a regular data file (the tree's stand-in for the device): nothing new yet.
        if (!fs::exists(dir_)) fail(ENODEV);
        if (std::chrono::steady_clock::now() >= deadline) return false;
        std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now(),
                                                                       std::chrono::milliseconds(5)));
        continue;
      }
      if (!fs::exists(dir_)) fail(ENODEV);
      if (std::chrono::steady_clock::now() >= deadline) return false;
    }
  }

 private:
  IioDeviceDesc describe(const fs::path& dir) const {
    IioDeviceDesc d;
    d.id = dir.filename().string();
    d.name = read_text(dir / "name").value_or("");
    std::error_code ec;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir / "scan_elements", ec)) files.push_back(e.path());
    for (const auto& f : files) {
      const std::string fn = f.filename().string();
      if (fn.rfind("in_", 0) != 0 || fn.size() < 7 || fn.substr(fn.size() - 3) != "_en") continue;
      IioChannelDesc c;
      c.id = fn.substr(3, fn.size() - 6);
      const fs::path se = dir / "scan_elements";
      const auto type_text = read_text(se / ("in_" + c.id + "_type"));
      const auto index = read_number(se / ("in_" + c.id + "_index"), c.id + " index");
      if (!type_text || !index) throw InputError(f.string(), 0, "", "channel " + c.id + " lacks its _type or _index");
      try {
        c.type = parse_iio_scan_type(*type_text);
      } catch (const std::invalid_argument& e) {
        throw InputError((se / ("in_" + c.id + "_type")).string(), 1, "", e.what());
      }
      c.index = static_cast<long>(*index);
      scale_and_offset(dir, c);
      d.channels.push_back(c);
    }
    std::sort(d.channels.begin(), d.channels.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
    // Channels with only a raw value (drivers without a buffer, or channels outside it), by name.
    std::vector<std::string> raw_only;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string fn = e.path().filename().string();
      if (fn.rfind("in_", 0) != 0 || fn.size() < 8 || fn.substr(fn.size() - 4) != "_raw") continue;
      const std::string id = fn.substr(3, fn.size() - 7);
      if (std::none_of(d.channels.begin(), d.channels.end(), [&](const auto& c) { return c.id == id; }))
        raw_only.push_back(id);
    }
    std::sort(raw_only.begin(), raw_only.end());
    for (const auto& id : raw_only) {
      IioChannelDesc c;
      c.id = id;
      c.index = -1;
      c.buffered = false;
      scale_and_offset(dir, c);
      d.channels.push_back(c);
    }
    return d;
  }

  // in_<id>_scale / _offset, else the type's shared in_<type>_scale / _offset.
  static void scale_and_offset(const fs::path& dir, IioChannelDesc& c) {
    const std::string type = iio_channel_type(c.id);
    c.scale = read_number(dir / ("in_" + c.id + "_scale"), c.id + " scale");
    if (!c.scale) c.scale = read_number(dir / ("in_" + type + "_scale"), c.id + " scale");
    auto off = read_number(dir / ("in_" + c.id + "_offset"), c.id + " offset");
    if (!off) off = read_number(dir / ("in_" + type + "_offset"), c.id + " offset");
    c.offset = off.value_or(0.0);
  }

  std::int64_t read_raw(std::size_t channel) override {
    const fs::path p = dir_ / ("in_" + desc_.channels.at(channel).id + "_raw");
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail(errno == ENOENT ? ENODEV : errno);
    char buf[64];
    const ssize_t n = ::read(fd, buf, sizeof buf - 1);
    const int e = errno;
    ::close(fd);
    if (n < 0) fail(e);
    buf[n] = 0;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(buf, &end, 10);
    if (end == buf || errno != 0 || (*end != 0 && *end != '\n'))
      throw InputError(p.string(), 1, "", "not an integer raw value: '" + std::string(buf, static_cast<std::size_t>(n)) + "'");
    return v;
  }

  void write(const fs::path& p, const std::string& value, bool required) const {
    const int e = write_text(p, value);
    if (e != 0 && required) throw InputError(p.string(), 0, "", "cannot write '" + value + "': " + errno_why(e));
  }

  bool decode(std::vector<std::int64_t>& values) {
    if (scan_bytes_ == 0) return false;
    const std::size_t scans = pending_.size() / scan_bytes_;
    for (std::size_t s = 0; s < scans; ++s) {
      const std::uint8_t* scan = pending_.data() + s * scan_bytes_;
      for (std::size_t c = 0; c < types_.size(); ++c) values.push_back(iio_scan_decode(types_[c], scan + offsets_[c]));
    }
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(scans * scan_bytes_));
    return scans > 0;
  }

  [[noreturn]] void fail(int e) const {
    if (e == ENODEV) throw InputError(where_, 0, "", desc_.id + " vanished (device removed or driver unbound)");
    throw InputError(where_, 0, "", "reading " + desc_.id + ": " + errno_why(e));
  }

  std::string root_;
  fs::path dir_;
  std::string where_;
  IioDeviceDesc desc_;
  std::vector<IioScanType> types_;
  std::vector<std::size_t> offsets_;
  std::size_t scan_bytes_ = 0;
  std::vector<std::uint8_t> pending_;
  int fd_ = -1;
  bool started_ = false;
};

}  // namespace

std::unique_ptr<IioBackend> make_iio_sysfs_backend(const std::string& root, const std::string& device) {
  return std::make_unique<SysfsBackend>(root, device);
}

}  // namespace devices

IioDeviceDesc describe_iio_sysfs(const std::string& root, const std::string& device) {
  return devices::make_iio_sysfs_backend(root, device)->desc();
}

}  // namespace memsnav::io
