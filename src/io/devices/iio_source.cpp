// The "iio:" source (see include/memsnav/io/iio_source.hpp): spec, channel mapping, frames, stats.
#include "memsnav/io/iio_source.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>

#include "device_spec.hpp"
#include "iio_backend.hpp"
#include "slot_pacer.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace {

// IIO ABI unit of a scaled channel type, and the factor to memsnav's unit (temp: milli degC -> degC,
// pressure: kPa -> hPa). nullopt: no known unit, the channel stays in counts.
struct AbiUnit {
  Unit unit;
  double factor;
};
std::optional<AbiUnit> abi_unit(const std::string& type) {
  if (type == "voltage") return AbiUnit{Unit::mV, 1.0};
  if (type == "accel") return AbiUnit{Unit::mps2, 1.0};
  if (type == "anglvel") return AbiUnit{Unit::radps, 1.0};
  if (type == "temp") return AbiUnit{Unit::degC, 1e-3};
  if (type == "magn") return AbiUnit{Unit::gauss, 1.0};
  if (type == "pressure") return AbiUnit{Unit::hPa, 10.0};
  return std::nullopt;
}

struct Mapped {
  std::size_t scan_pos = 0;  // position among the enabled channels
  double scale = 1.0;        // value = (raw + offset) * scale
  double offset = 0.0;
  std::int64_t min = 0, max = 0;
};

class IioSource final : public PollingSource {
 public:
  IioSource(std::unique_ptr<devices::IioBackend> backend, const IioSourceSpec& spec, const SourceOptions& options)
      : backend_(std::move(backend)), where_("iio:" + spec.device) {
    const IioDeviceDesc& d = backend_->desc();
    raw_mode_ = choose_mode(d, spec);
    std::vector<IioChannelSelect> sel = spec.channels;
    if (sel.empty())
      for (const auto& c : d.channels)
        if (c.id != "timestamp" && (raw_mode_ || c.buffered)) sel.push_back({c.id, c.id});
    if (sel.empty()) throw InputError(where_, 0, "channels", d.id + " has no input channels");
    if (sel.size() > kMaxChannels) throw InputError(where_, 0, "channels", "more than 32 channels");
    std::vector<std::size_t> chosen;
    for (const auto& s : sel) chosen.push_back(channel_index(d, s.channel));
    const auto ts = find(d, "timestamp");
    std::vector<std::size_t> enabled = chosen;
    if (ts && !raw_mode_) enabled.push_back(*ts);
    std::sort(enabled.begin(), enabled.end());
    enabled.erase(std::unique(enabled.begin(), enabled.end()), enabled.end());
    stride_ = enabled.size();
    const auto pos = [&](std::size_t i) {
      return static_cast<std::size_t>(std::find(enabled.begin(), enabled.end(), i) - enabled.begin());
    };
    if (ts && !raw_mode_) ts_pos_ = pos(*ts);
    for (std::size_t k = 0; k < sel.size(); ++k) map_channel(d.channels[chosen[k]], sel[k].name, pos(chosen[k]));
    if (raw_mode_) {
      pacer_.emplace(*spec.rate_hz);
      raw_channels_ = chosen;
      rate_hz_ = *spec.rate_hz;
    } else {
      const std::size_t buffer = spec.buffer > 0 ? spec.buffer
                                 : std::max<std::size_t>(64, static_cast<std::size_t>(spec.rate_hz.value_or(128.0) / 2));
      backend_->start(enabled, spec.rate_hz, spec.trigger, buffer);
      rate_hz_ = backend_->sampling_frequency().value_or(spec.rate_hz.value_or(0.0));
    }
    describe_info(d, chosen, options, ts.has_value() && !raw_mode_);
  }

  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }

  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override {
    if (raw_mode_) return poll_raw(out, timeout);
    if (queue_.empty()) {
      raw_.clear();
      if (!backend_->read(timeout, raw_)) {
        ++stats_.timeouts;
        return PollStatus::timeout;
      }
      frames_from(raw_);
      if (queue_.empty()) {
        ++stats_.timeouts;
        return PollStatus::timeout;
      }
    }
    out = queue_.front();
    queue_.pop_front();
    stamp(out);
    return PollStatus::frame;
  }

 private:
  std::optional<std::size_t> find(const IioDeviceDesc& d, const std::string& id) const {
    const std::string bare = id.rfind("in_", 0) == 0 ? id.substr(3) : id;
    for (std::size_t i = 0; i < d.channels.size(); ++i)
      if (d.channels[i].id == bare) return i;
    return std::nullopt;
  }

  // Buffered unless mode=raw, or the device has no buffer at all (mcp320x: in_voltageN_raw only).
  bool choose_mode(const IioDeviceDesc& d, const IioSourceSpec& spec) const {
    const bool any_buffered = std::any_of(d.channels.begin(), d.channels.end(), [](const auto& c) { return c.buffered; });
    const bool raw = spec.mode == "raw" || (spec.mode.empty() && !any_buffered);
    if (spec.mode == "buffer" && !any_buffered)
      throw InputError(where_, 0, "mode", d.id + " has no buffer (no scan elements); use mode=raw with rate=HZ");
    if (raw && !spec.rate_hz) throw InputError(where_, 0, "rate", "reading " + d.id + " by raw values needs rate=HZ");
    if (raw && !spec.trigger.empty()) throw InputError(where_, 0, "trigger", "a trigger is for buffered reads");
    return raw;
  }

  std::size_t channel_index(const IioDeviceDesc& d, const std::string& channel) const {
    const auto i = find(d, channel);
    if (!i) {
      std::string have;
      for (const auto& c : d.channels) have += (have.empty() ? "" : ", ") + c.id;
      throw InputError(where_, 0, "channels", d.id + " has no channel '" + channel + "' (it has: " + have + ")");
    }
    if (d.channels[*i].id == "timestamp")
      throw InputError(where_, 0, "channels", "the timestamp is the frame time, not a channel");
    if (!raw_mode_ && !d.channels[*i].buffered)
      throw InputError(where_, 0, "channels", channel + " of " + d.id + " is not in its buffer (no scan element); use mode=raw");
    return *i;
  }

  void map_channel(const IioChannelDesc& c, const std::string& name, std::size_t scan_pos) {
    const bool typed = c.type.bits > 0;  // raw-only channels have no scan type: no saturation check
    Mapped m{scan_pos, 1.0, 0.0, typed ? iio_scan_min(c.type) : INT64_MIN, typed ? iio_scan_max(c.type) : INT64_MAX};
    const auto u = c.scale ? abi_unit(devices::iio_channel_type(c.id)) : std::nullopt;
    Unit unit = Unit::counts;
    if (u) {
      unit = u->unit;
      m.scale = *c.scale * u->factor;
      m.offset = c.offset;
    }
    layout_.channels.push_back({name + "_" + std::string(unit_suffix(unit)), unit});
    map_.push_back(m);
  }

  void describe_info(const IioDeviceDesc& d, const std::vector<std::size_t>& chosen, const SourceOptions& options,
                     bool timestamps) {
    info_.profile = options.testbed;
    info_.rate_hz = rate_hz_;
    info_.device = where_ + " " + d.id + (d.name.empty() ? "" : " (" + d.name + ")");
    info_.time_source = timestamps ? "IIO timestamp channel"
                        : raw_mode_ ? "steady clock at each raw read"
                                    : "steady clock at buffer reads";
    info_.extra.emplace_back("iio_device", d.id);
    if (!d.name.empty()) info_.extra.emplace_back("iio_name", d.name);
    info_.extra.emplace_back("iio_mode", raw_mode_ ? "raw" : "buffer");
    for (std::size_t k = 0; k < chosen.size(); ++k) {
      const IioChannelDesc& c = d.channels[chosen[k]];
      std::ostringstream s;
      s << c.id;
      if (c.type.bits > 0) s << " " << iio_scan_type_text(c.type);
      if (c.scale) s << " scale " << *c.scale;
      info_.extra.emplace_back("iio_channel_" + layout_.channels[k].name, s.str());
    }
  }

  PollStatus poll_raw(Frame& out, std::chrono::nanoseconds timeout) {
    if (!pacer_->wait(timeout, stats_)) return PollStatus::timeout;
    out = Frame{};
    out.t_ns = devices::steady_now_ns();
    for (std::size_t k = 0; k < map_.size(); ++k) {
      const std::int64_t v = backend_->read_raw(raw_channels_[k]);
      if (v <= map_[k].min || v >= map_[k].max) out.saturated |= 1U << k;
      out.value[k] = (static_cast<double>(v) + map_[k].offset) * map_[k].scale;
    }
    out.seq = pacer_->slot();
    pacer_->advance();
    ++stats_.frames;
    return PollStatus::frame;
  }

  void frames_from(const std::vector<std::int64_t>& raw) {
    const std::size_t n = raw.size() / stride_;
    const std::int64_t now = devices::steady_now_ns();
    const double period_ns = rate_hz_ > 0.0 ? 1e9 / rate_hz_ : 0.0;
    for (std::size_t s = 0; s < n; ++s) {
      const std::int64_t* scan = raw.data() + s * stride_;
      Frame f;
      if (ts_pos_) f.t_ns = scan[*ts_pos_];
      else f.t_ns = now - static_cast<std::int64_t>(std::llround(static_cast<double>(n - 1 - s) * period_ns));
      check_time(f.t_ns, period_ns);
      for (std::size_t k = 0; k < map_.size(); ++k) {
        const Mapped& m = map_[k];
        const std::int64_t v = scan[m.scan_pos];
        if (v <= m.min || v >= m.max) f.saturated |= 1U << k;
        f.value[k] = (static_cast<double>(v) + m.offset) * m.scale;
      }
      queue_.push_back(f);
    }
  }

  // Times strictly increase (the run flow needs it): equal or earlier stamps are nudged; jumps of more
  // than 1.5 periods count as gaps with the scans they lost.
  void check_time(std::int64_t& t, double period_ns) {
    if (last_t_ && t <= *last_t_) {
      t = *last_t_ + 1;
      ++stats_.duplicate_times;
    } else if (last_t_ && period_ns > 0.0 && static_cast<double>(t - *last_t_) > 1.5 * period_ns) {
      ++stats_.time_gaps;
      ++stats_.sequence_gaps;
      stats_.dropped_frames += static_cast<std::uint64_t>(std::llround(static_cast<double>(t - *last_t_) / period_ns)) - 1;
    }
    last_t_ = t;
  }

  std::unique_ptr<devices::IioBackend> backend_;
  std::string where_;
  Layout layout_;
  RecordingInfo info_;
  std::vector<Mapped> map_;
  std::size_t stride_ = 0;
  std::optional<std::size_t> ts_pos_;
  double rate_hz_ = 0.0;
  std::vector<std::int64_t> raw_;
  std::deque<Frame> queue_;
  std::optional<std::int64_t> last_t_;
  bool raw_mode_ = false;
  std::optional<devices::SlotPacer> pacer_;
  std::vector<std::size_t> raw_channels_;  // device channel of each layout channel (raw mode)
};

}  // namespace

IioSourceSpec parse_iio_source_spec(const std::string& rest) {
  const std::string where = "iio:" + rest;
  IioSourceSpec s;
  const auto comma = rest.find(',');
  s.device = rest.substr(0, comma);
  if (s.device.empty()) throw InputError(where, 0, "device", "expected iio:DEVICE[,key=value...] (e.g. iio:ads1015)");
  if (comma == std::string::npos) return s;
  for (const auto& [k, v] : devices::split_options(rest.substr(comma + 1), where, {"channels"})) {
    if (k == "channels") {
      for (const auto& item : devices::split_list(v)) {
        const auto colon = item.find(':');
        IioChannelSelect c{item, item};
        if (colon != std::string::npos) c = {item.substr(0, colon), item.substr(colon + 1)};
        if (c.name.rfind("in_", 0) == 0 && colon == std::string::npos) c.name = c.name.substr(3);
        // Names become column names and ids sysfs file names: no spaces, control bytes or separators
        // (which would also not survive the spec written back, io/source_spec.hpp).
        const auto bad = [](const std::string& x) {
          return x.empty() || std::any_of(x.begin(), x.end(), [](char ch) {
                   const auto u = static_cast<unsigned char>(ch);
                   return u <= 0x20 || u == 0x7f || ch == '=' || ch == ',' || ch == '+';
                 });
        };
        if (bad(c.name) || bad(c.channel) || c.name.find(':') != std::string::npos)
          throw InputError(where, 0, k,
                           "bad channel '" + shown_excerpt(item) + "' ([NAME:]CHANNEL, no spaces or control bytes)");
        for (const auto& o : s.channels)
          if (o.name == c.name) throw InputError(where, 0, k, "channel name '" + c.name + "' given twice");
        s.channels.push_back(c);
      }
    } else if (k == "rate") {
      s.rate_hz = parse_double(v, where, 0, k);
      if (!(*s.rate_hz > 0.0 && *s.rate_hz <= 1e6)) throw InputError(where, 0, k, "must be in (0, 1e6] Hz");
    } else if (k == "root") {
      if (v.empty()) throw InputError(where, 0, k, "empty directory");
      s.root = v;
    } else if (k == "trigger") {
      if (v.empty()) throw InputError(where, 0, k, "empty trigger name");
      s.trigger = v;
    } else if (k == "mode") {
      if (v != "buffer" && v != "raw") throw InputError(where, 0, k, "expected buffer or raw");
      s.mode = v;
    } else if (k == "uri") {
      s.uri = v;
    } else if (k == "buffer") {
      const long long n = parse_integer(v, where, 0, k);
      if (n < 2 || n > 1'000'000) throw InputError(where, 0, k, "must be 2..1000000 scans");
      s.buffer = static_cast<std::size_t>(n);
    } else {
      throw InputError(where, 0, k, "unknown key (channels, rate, trigger, mode, root, uri, buffer)");
    }
  }
  if (!s.root.empty() && !s.uri.empty()) throw InputError(where, 0, "uri", "give root= or uri=, not both");
  return s;
}

std::unique_ptr<Source> open_iio_source(const IioSourceSpec& spec, const SourceOptions& options) {
  auto backend = spec.root.empty() ? devices::make_iio_libiio_backend(spec.uri, spec.device)
                                   : devices::make_iio_sysfs_backend(spec.root, spec.device);
  return std::make_unique<IioSource>(std::move(backend), spec, options);
}

}  // namespace memsnav::io
