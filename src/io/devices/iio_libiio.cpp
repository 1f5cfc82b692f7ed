// The IIO device through libiio (Debian's 0.24): the local context (/sys/bus/iio + /dev/iio:deviceN),
// or any context URI (ip:HOST of a remote iiod, xml:FILE for a description without data). Buffers are
// non-blocking and waited on with poll(2) on iio_buffer_get_poll_fd, so poll() timeouts hold;
// samples are converted by iio_channel_convert.
#include <iio.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "iio_backend.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace devices {
namespace {

std::string iio_error(int err) {
  char buf[256];
  ::iio_strerror(err < 0 ? -err : err, buf, sizeof buf);
  return buf;
}

struct Context {
  iio_context* ctx = nullptr;
  Context(const std::string& uri, const std::string& device) {
    errno = 0;
    ctx = uri.empty() ? ::iio_create_local_context() : ::iio_create_context_from_uri(uri.c_str());
    if (!ctx) {
      const int e = errno;
      const std::string which = uri.empty() ? "libiio's local context" : "libiio context '" + uri + "'";
      const std::string why = (uri.empty() && (e == ENOENT || e == 0))
                                  ? "no IIO devices on this system (/sys/bus/iio missing: is the driver or "
                                    "dtoverlay loaded?)"
                                  : iio_error(e);
      throw InputError("iio:" + device, 0, "device", "cannot open " + which + ": " + why);
    }
  }
  ~Context() { ::iio_context_destroy(ctx); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

iio_device* find(iio_context* ctx, const std::string& device) {
  std::string name = device;
  if (!device.empty() && device.find_first_not_of("0123456789") == std::string::npos) name = "iio:device" + device;
  if (iio_device* d = ::iio_context_find_device(ctx, name.c_str())) return d;
  std::string list;
  for (unsigned i = 0; i < ::iio_context_get_devices_count(ctx); ++i) {
    const iio_device* d = ::iio_context_get_device(ctx, i);
    const char* n = ::iio_device_get_name(d);
    list += (list.empty() ? "" : ", ") + std::string(::iio_device_get_id(d)) + (n ? std::string(" (") + n + ")" : "");
  }
  throw InputError("iio:" + device, 0, "device",
                   "no IIO device '" + device + "'" + (list.empty() ? " (no devices)" : " (devices: " + list + ")"));
}

// Input scan elements of a device, by scan index, with their libiio channel objects.
std::vector<std::pair<IioChannelDesc, iio_channel*>> scan_channels(iio_device* dev) {
  std::vector<std::pair<IioChannelDesc, iio_channel*>> out;
  for (unsigned i = 0; i < ::iio_device_get_channels_count(dev); ++i) {
    iio_channel* ch = ::iio_device_get_channel(dev, i);
    if (::iio_channel_is_output(ch)) continue;
    IioChannelDesc c;
    c.id = ::iio_channel_get_id(ch);
    if (!::iio_channel_is_scan_element(ch)) {  // a raw value only (no buffer for it)
      if (!::iio_channel_find_attr(ch, "raw")) continue;
      c.index = -1;
      c.buffered = false;
      double v = 0.0;
      if (::iio_channel_find_attr(ch, "scale") && ::iio_channel_attr_read_double(ch, "scale", &v) == 0) c.scale = v;
      if (::iio_channel_find_attr(ch, "offset") && ::iio_channel_attr_read_double(ch, "offset", &v) == 0) c.offset = v;
      out.emplace_back(c, ch);
      continue;
    }
    const iio_data_format* f = ::iio_channel_get_data_format(ch);
    c.index = ::iio_channel_get_index(ch);
    c.type.big_endian = f->is_be;
    c.type.is_signed = f->is_signed;
    c.type.bits = f->bits;
    c.type.storage_bits = f->length;
    c.type.shift = f->shift;
    c.type.repeat = f->repeat > 0 ? f->repeat : 1;
    if (f->with_scale) c.scale = f->scale;
    double off = 0.0;
    if (::iio_channel_find_attr(ch, "offset") && ::iio_channel_attr_read_double(ch, "offset", &off) == 0) c.offset = off;
    out.emplace_back(c, ch);
  }
  // Scan elements by scan index, then the raw-only channels by id.
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    if (a.first.buffered != b.first.buffered) return a.first.buffered;
    return a.first.buffered ? a.first.index < b.first.index : a.first.id < b.first.id;
  });
  return out;
}

IioDeviceDesc describe(iio_device* dev, const std::vector<std::pair<IioChannelDesc, iio_channel*>>& chans) {
  IioDeviceDesc d;
  d.id = ::iio_device_get_id(dev);
  const char* n = ::iio_device_get_name(dev);
  d.name = n ? n : "";
  for (const auto& c : chans) d.channels.push_back(c.first);
  return d;
}

// A converted element (host order, sign-extended to its storage size) as int64.
std::int64_t converted(const IioScanType& t, const void* p) {
  // Each branch converts on its own: a ?: of int32_t and uint32_t would make -1 into 4294967295.
  using I = std::int64_t;
  switch (t.storage_bits) {
    case 8: return t.is_signed ? I{*static_cast<const std::int8_t*>(p)} : I{*static_cast<const std::uint8_t*>(p)};
    case 16: return t.is_signed ? I{*static_cast<const std::int16_t*>(p)} : I{*static_cast<const std::uint16_t*>(p)};
    case 32: return t.is_signed ? I{*static_cast<const std::int32_t*>(p)} : I{*static_cast<const std::uint32_t*>(p)};
    default: return *static_cast<const std::int64_t*>(p);
  }
}

class LibiioBackend final : public IioBackend {
 public:
  LibiioBackend(const std::string& uri, const std::string& device) : ctx_(uri, device), where_("iio:" + device) {
    dev_ = find(ctx_.ctx, device);
    chans_ = scan_channels(dev_);
    desc_ = describe(dev_, chans_);
  }
  ~LibiioBackend() override {
    if (buf_) ::iio_buffer_destroy(buf_);
  }
  LibiioBackend(const LibiioBackend&) = delete;
  LibiioBackend& operator=(const LibiioBackend&) = delete;

  const IioDeviceDesc& desc() const override { return desc_; }

  void start(const std::vector<std::size_t>& enabled, std::optional<double> rate_hz, const std::string& trigger,
             std::size_t buffer) override {
    for (auto& c : chans_) ::iio_channel_disable(c.second);
    for (const std::size_t i : enabled) {
      ::iio_channel_enable(chans_[i].second);
      enabled_.push_back(chans_[i]);
    }
    if (rate_hz) {
      if (!::iio_device_find_attr(dev_, "sampling_frequency"))
        throw InputError(where_, 0, "rate", desc_.id + " has no sampling_frequency to set");
      if (const int r = ::iio_device_attr_write_double(dev_, "sampling_frequency", *rate_hz); r < 0)
        throw InputError(where_, 0, "rate", "cannot set sampling_frequency of " + desc_.id + ": " + iio_error(r));
    }
    if (!trigger.empty()) {
      const iio_device* t = ::iio_context_find_device(ctx_.ctx, trigger.c_str());
      if (!t || !::iio_device_is_trigger(t))
        throw InputError(where_, 0, "trigger", "no IIO trigger '" + trigger + "' (create one, e.g. an hrtimer trigger)");
      if (const int r = ::iio_device_set_trigger(dev_, t); r < 0)
        throw InputError(where_, 0, "trigger", "cannot attach trigger '" + trigger + "': " + iio_error(r));
    }
    if (::iio_device_find_attr(dev_, "current_timestamp_clock")) {
      const ssize_t ignored = ::iio_device_attr_write(dev_, "current_timestamp_clock", "monotonic");
      (void)ignored;  // older kernels: the timestamps stay CLOCK_REALTIME
    }
    errno = 0;
    buf_ = ::iio_device_create_buffer(dev_, buffer, false);
    if (!buf_) {
      const int e = errno;
      throw InputError(where_, 0, "", "cannot start the buffer of " + desc_.id + ": " +
                                          (e == EACCES || e == EPERM ? "permission denied (group iio, or a udev rule)"
                                           : e == EBUSY             ? "device busy (another program reads it)"
                                                                    : iio_error(e)));
    }
    if (const int r = ::iio_buffer_set_blocking_mode(buf_, false); r < 0)
      throw InputError(where_, 0, "", "cannot make the buffer non-blocking: " + iio_error(r));
  }

  std::optional<double> sampling_frequency() const override {
    double v = 0.0;
    if (::iio_device_find_attr(dev_, "sampling_frequency") &&
        ::iio_device_attr_read_double(dev_, "sampling_frequency", &v) == 0)
      return v;
    return std::nullopt;
  }

  bool read(std::chrono::nanoseconds timeout, std::vector<std::int64_t>& values) override {
    const int fd = ::iio_buffer_get_poll_fd(buf_);
    if (fd >= 0) {
      pollfd p{fd, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>((timeout.count() + 999'999) / 1'000'000));
      if (r == 0) return false;
      if (r < 0) return errno == EINTR ? false : fail(errno);
    }
    const ssize_t n = ::iio_buffer_refill(buf_);
    if (n == -EAGAIN) return false;
    if (n < 0) return fail(static_cast<int>(-n));
    const ptrdiff_t step = ::iio_buffer_step(buf_);
    const auto* end = static_cast<const std::uint8_t*>(::iio_buffer_end(buf_));
    if (enabled_.empty() || step <= 0) return false;
    std::vector<const std::uint8_t*> first;
    for (const auto& c : enabled_) first.push_back(static_cast<const std::uint8_t*>(::iio_buffer_first(buf_, c.second)));
    const std::uint8_t* base = first.front();
    std::uint8_t host[8];
    for (std::size_t k = 0; base + static_cast<ptrdiff_t>(k) * step < end; ++k) {
      for (std::size_t c = 0; c < enabled_.size(); ++c) {
        ::iio_channel_convert(enabled_[c].second, host, first[c] + static_cast<ptrdiff_t>(k) * step);
        values.push_back(converted(enabled_[c].first.type, host));
      }
    }
    return true;
  }

  std::int64_t read_raw(std::size_t channel) override {
    long long v = 0;
    if (const int r = ::iio_channel_attr_read_longlong(chans_.at(channel).second, "raw", &v); r < 0) fail(-r);
    return v;
  }

 private:
  bool fail(int e) const {
    if (e == ENODEV) throw InputError(where_, 0, "", desc_.id + " vanished (device removed or driver unbound)");
    throw InputError(where_, 0, "", "reading " + desc_.id + ": " + iio_error(e));
  }

  Context ctx_;
  std::string where_;
  iio_device* dev_ = nullptr;
  std::vector<std::pair<IioChannelDesc, iio_channel*>> chans_, enabled_;
  IioDeviceDesc desc_;
  iio_buffer* buf_ = nullptr;
};

}  // namespace

std::unique_ptr<IioBackend> make_iio_libiio_backend(const std::string& uri, const std::string& device) {
  return std::make_unique<LibiioBackend>(uri, device);
}

}  // namespace devices

IioDeviceDesc describe_iio_libiio(const std::string& uri, const std::string& device) {
  return devices::make_iio_libiio_backend(uri, device)->desc();
}

std::int64_t libiio_convert(const std::string& uri, const std::string& device, const std::string& channel,
                            std::span<const std::uint8_t> storage) {
  devices::Context ctx(uri, device);
  iio_device* dev = devices::find(ctx.ctx, device);
  for (const auto& [desc, ch] : devices::scan_channels(dev)) {
    if (desc.id != channel) continue;
    if (!desc.buffered) throw InputError("iio:" + device, 0, "channels", channel + " is not a scan element");
    if (storage.size() < desc.type.storage_bits / 8) throw std::invalid_argument("libiio_convert: storage too short");
    std::uint8_t host[8]{};
    ::iio_channel_convert(ch, host, storage.data());
    return devices::converted(desc.type, host);
  }
  throw InputError("iio:" + device, 0, "channels", "no scan element '" + channel + "'");
}

}  // namespace memsnav::io
