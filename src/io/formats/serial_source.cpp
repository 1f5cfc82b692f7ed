#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/serial.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace {
constexpr auto kReopenInterval = std::chrono::milliseconds(100);
constexpr std::size_t kMaxPending = 100000;  // samples held while waiting for the header frame

std::string open_error_text(SerialOpenError e, const std::string& detail, int baud) {
  switch (e) {
    case SerialOpenError::not_found: return "no such serial port (is the device plugged in? ls /dev/serial/by-id)";
    case SerialOpenError::permission_denied:
      return "permission denied (add the user to the 'dialout' group: sudo usermod -aG dialout $USER, then log in again)";
    case SerialOpenError::busy: return "port busy: another program has it open";
    case SerialOpenError::not_a_tty: return "not a serial port: " + detail;
    case SerialOpenError::other:
    case SerialOpenError::none: break;
  }
  return "cannot open at " + std::to_string(baud) + " baud: " + detail;
}
}  // namespace

SerialSpec parse_serial_spec(const std::string& rest) {
  const std::string where = "serial:" + rest;
  SerialSpec s;
  const auto comma = rest.find(',');
  s.port = rest.substr(0, comma);
  if (s.port.empty()) throw InputError(where, 0, "port", "missing port (e.g. serial:/dev/ttyACM0)");
  std::size_t start = comma == std::string::npos ? rest.size() : comma + 1;
  while (start < rest.size()) {
    std::size_t end = rest.find(',', start);
    if (end == std::string::npos) end = rest.size();
    const std::string kv = rest.substr(start, end - start);
    start = end + 1;
    if (kv.empty()) continue;
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw InputError(where, 0, kv, "expected key=value");
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "baud") {
      const long long b = parse_integer(v, where, 0, k);
      if (b < 50 || b > 4000000) throw InputError(where, 0, k, "must be 50..4000000 bits/s");
      s.baud = static_cast<int>(b);
    } else if (k == "timeout_ms") {
      const long long t = parse_integer(v, where, 0, k);
      if (t < 1 || t > 3600000) throw InputError(where, 0, k, "must be 1..3600000 ms");
      s.timeout = std::chrono::milliseconds(t);
    } else if (k == "reconnect_s") {
      const double r = parse_double(v, where, 0, k);
      if (!(r >= 0.0 && r <= 86400.0)) throw InputError(where, 0, k, "must be 0..86400 s");
      s.reconnect_s = r;
    } else if (k == "profile") {
      s.profile = v;
    } else {
      throw InputError(where, 0, k, "unknown key (allowed: baud, timeout_ms, reconnect_s, profile)");
    }
  }
  return s;
}

SerialSource::SerialSource(SerialSpec spec, const SourceOptions& options) : spec_(std::move(spec)) {
  open_port();
  const auto deadline = Clock::now() + spec_.timeout;
  serial::Message m;
  for (;;) {
    if (!read_message(m, deadline)) {
      const auto& d = decoder_.stats();
      std::string why;
      if (d.bytes == 0) why = "no data at all (is the device running? does it send at " + std::to_string(spec_.baud) + " baud?)";
      else if (d.sample_frames > 0)
        why = std::to_string(d.sample_frames) + " sample frames but no header frame (the device must send its header at start and every second)";
      else
        why = std::to_string(d.bytes) + " bytes but no valid frame (" + std::to_string(d.crc_errors) +
              " CRC errors): wrong baud rate, or not the memsnav serial protocol v1";
      throw InputError(where(), 0, "", "no header frame within " + std::to_string(spec_.timeout.count()) + " ms: " + why);
    }
    if (m.type == serial::FrameType::header) break;
    if (pending_.size() < kMaxPending) pending_.push_back(m);
  }
  set_layout(m.header, options);
}

void SerialSource::open_port() {
  const SerialOpenError e = port_.open(spec_.port, spec_.baud, last_open_error_);
  if (e != SerialOpenError::none) throw InputError(where(), 0, "", open_error_text(e, last_open_error_, spec_.baud));
  last_valid_ = Clock::now();
  bytes_at_last_valid_ = decoder_.stats().bytes;
}

void SerialSource::set_layout(const serial::DeviceHeader& h, const SourceOptions& options) {
  header_ = h;
  for (const auto& name : h.channels) {
    const auto unit = unit_from_channel_name(name);
    if (!unit) {
      layout_.channels.push_back({name + "_counts", Unit::counts});
    } else if (*unit != Unit::counts) {
      throw InputError(where(), 0, name, "channel name carries a unit other than counts (the protocol carries ADC counts)");
    } else {
      layout_.channels.push_back({name, Unit::counts});
    }
  }
  info_.profile = !spec_.profile.empty() ? spec_.profile : !h.profile.empty() ? h.profile : options.testbed;
  info_.rate_hz = h.period_us > 0 ? 1e6 / static_cast<double>(h.period_us) : 0.0;
  info_.device = where() + (h.device.empty() ? "" : " (" + h.device + ")");
  info_.time_source = "microcontroller clock (us)";
  info_.extra.emplace_back("adc_bits", std::to_string(h.adc_bits));
  info_.extra.emplace_back("serial_protocol", std::to_string(serial::kProtocolVersion));
  if (!h.device.empty()) info_.extra.emplace_back("serial_device", h.device);
}

void SerialSource::check_header(const serial::DeviceHeader& h) const {
  if (h.channels != header_.channels || h.adc_bits != header_.adc_bits || h.signed_counts != header_.signed_counts)
    throw InputError(where(), 0, "", "the device's layout changed mid-stream (channels, ADC bits or signedness): restart the recording");
}

void SerialSource::lost_connection(Clock::time_point now) {
  port_.close();
  decoder_.reset_stream();
  disconnected_at_ = now;
  last_try_ = now;
  ++disconnects_;
}

bool SerialSource::try_reconnect(Clock::time_point now) {
  if (now - last_try_ >= kReopenInterval) {
    last_try_ = now;
    if (port_.open(spec_.port, spec_.baud, last_open_error_) == SerialOpenError::none) {
      ++reconnects_;
      last_valid_ = now;
      bytes_at_last_valid_ = decoder_.stats().bytes;
      return true;
    }
  }
  const double away_s = std::chrono::duration<double>(now - disconnected_at_).count();
  if (away_s > spec_.reconnect_s)
    throw InputError(where(), 0, "",
                     "the device vanished and did not come back within " + std::to_string(spec_.reconnect_s) +
                         " s (" + std::to_string(stats_.frames) + " frames received; last error: " + last_open_error_ + ")");
  return false;
}

bool SerialSource::read_message(serial::Message& m, Clock::time_point deadline) {
  std::uint8_t buf[512];
  for (;;) {
    if (decoder_.next(m)) {
      last_valid_ = Clock::now();
      bytes_at_last_valid_ = decoder_.stats().bytes;
      return true;
    }
    auto now = Clock::now();
    if (!port_.is_open()) {
      if (!try_reconnect(now)) {
        if (now >= deadline) return false;
        std::this_thread::sleep_until(std::min(deadline, last_try_ + kReopenInterval));
      }
      continue;
    }
    // Lost sync for good (after the header; before it the constructor says what it saw).
    if (!layout_.channels.empty() && decoder_.stats().bytes > bytes_at_last_valid_ && now - last_valid_ > spec_.timeout) {
      const auto& d = decoder_.stats();
      throw InputError(where(), 0, "",
                       "no valid frame for " + std::to_string(spec_.timeout.count()) + " ms although " +
                           std::to_string(d.bytes - bytes_at_last_valid_) + " bytes arrived (" +
                           std::to_string(d.crc_errors) + " CRC errors, " + std::to_string(d.resyncs) +
                           " resyncs): wrong baud rate, or not the memsnav serial protocol v1");
    }
    if (now >= deadline) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    const long n = port_.read_some(buf, sizeof buf, std::min(left, std::chrono::milliseconds(100)));
    if (n < 0) {
      lost_connection(Clock::now());
      continue;
    }
    if (n > 0) decoder_.push(buf, static_cast<std::size_t>(n));
  }
}

void SerialSource::fill(const serial::Message& m, bool before_header, Frame& out) {
  const serial::SampleRecord& s = m.sample;
  if (s.n != layout_.size())
    throw InputError(where(), 0, "", "sample frame with " + std::to_string(s.n) + " channels, the header says " +
                                         std::to_string(layout_.size()));
  if (!have_first_) {
    have_first_ = true;
    first_t_us_ = m.step.t_us;
  }
  out = Frame{};
  out.t_ns = (m.step.t_us - first_t_us_) * 1000;
  for (std::size_t i = 0; i < s.n; ++i) {
    std::int32_t c = s.counts[i];
    if (before_header && header_.signed_counts && c > 32767) c -= 65536;
    out.value[i] = static_cast<double>(c);
  }
  out.saturated = s.saturated;
  out.seq = m.step.seq;
  if (s.flags & serial::kFlagOverrun) ++overruns_;
  ++stats_.frames;
  stats_.sequence_gaps = decoder_.stats().sequence_gaps;
  stats_.dropped_frames = decoder_.stats().lost_frames;
}

PollStatus SerialSource::poll(Frame& out, std::chrono::nanoseconds timeout) {
  if (!pending_.empty()) {
    const serial::Message m = pending_.front();
    pending_.pop_front();
    fill(m, true, out);
    return PollStatus::frame;
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  serial::Message m;
  for (;;) {
    if (!read_message(m, deadline)) {
      ++stats_.timeouts;
      return PollStatus::timeout;
    }
    if (m.type == serial::FrameType::header) {
      check_header(m.header);
      continue;
    }
    fill(m, false, out);
    return PollStatus::frame;
  }
}

std::unique_ptr<Source> open_serial_source(const SerialSpec& spec, const SourceOptions& options) {
  return std::make_unique<SerialSource>(spec, options);
}

}  // namespace memsnav::io
