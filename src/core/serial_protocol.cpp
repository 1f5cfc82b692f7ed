#include "memsnav/core/serial_protocol.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace memsnav::serial {

namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
  if (s.size() > 255) throw std::invalid_argument("serial header: string longer than 255 bytes: " + s.substr(0, 20));
  out.push_back(static_cast<std::uint8_t>(s.size()));
  out.insert(out.end(), s.begin(), s.end());
}

// Wrap a payload into a frame appended to out.
void frame(FrameType type, const std::vector<std::uint8_t>& payload, std::vector<std::uint8_t>& out) {
  if (payload.size() > kMaxPayload) throw std::invalid_argument("serial frame: payload over 255 bytes");
  const std::size_t start = out.size();
  out.push_back(kSync0);
  out.push_back(kSync1);
  out.push_back(kProtocolVersion);
  out.push_back(static_cast<std::uint8_t>(type));
  out.push_back(static_cast<std::uint8_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint16_t crc = crc16_ccitt_false(out.data() + start + 2, out.size() - start - 2);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
}

bool valid_sample_length(std::size_t len) {
  for (std::size_t n = 1; n <= kMaxChannels; ++n)
    if (sample_payload_size(n) == len) return true;
  return false;
}

constexpr std::size_t kMinHeaderPayload = 11;  // adc, flags, period 4, n, device "", profile "", one 1-byte name
}  // namespace

std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b)
      crc = (crc & 0x8000U) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021U) : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

void encode_header(const DeviceHeader& h, std::vector<std::uint8_t>& out) {
  if (h.adc_bits < 1 || h.adc_bits > 16) throw std::invalid_argument("serial header: adc_bits must be 1..16");
  if (h.channels.empty() || h.channels.size() > kMaxChannels)
    throw std::invalid_argument("serial header: 1..32 channels");
  std::vector<std::uint8_t> p;
  p.push_back(static_cast<std::uint8_t>(h.adc_bits));
  p.push_back(h.signed_counts ? 0x01 : 0x00);
  put_u32(p, h.period_us);
  p.push_back(static_cast<std::uint8_t>(h.channels.size()));
  put_string(p, h.device);
  put_string(p, h.profile);
  for (const auto& c : h.channels) {
    if (c.empty()) throw std::invalid_argument("serial header: empty channel name");
    put_string(p, c);
  }
  frame(FrameType::header, p, out);
}

void encode_sample(const SampleRecord& s, bool signed_counts, std::vector<std::uint8_t>& out) {
  if (s.n < 1 || s.n > kMaxChannels) throw std::invalid_argument("serial sample: 1..32 channels");
  std::vector<std::uint8_t> p;
  p.reserve(sample_payload_size(s.n));
  put_u32(p, s.seq);
  put_u32(p, s.t_us);
  p.push_back(s.flags);
  p.push_back(s.n);
  for (std::size_t b = 0; b < (s.n + 7U) / 8U; ++b) p.push_back(static_cast<std::uint8_t>(s.saturated >> (8 * b)));
  for (std::size_t i = 0; i < s.n; ++i) {
    const std::int32_t c = s.counts[i];
    const bool ok = signed_counts ? (c >= -32768 && c <= 32767) : (c >= 0 && c <= 65535);
    if (!ok) throw std::invalid_argument("serial sample: count out of range: " + std::to_string(c));
    const auto w = static_cast<std::uint16_t>(c & 0xFFFF);
    p.push_back(static_cast<std::uint8_t>(w & 0xFF));
    p.push_back(static_cast<std::uint8_t>(w >> 8));
  }
  frame(FrameType::sample, p, out);
}

bool decode_header_payload(const std::uint8_t* p, std::size_t len, DeviceHeader& out) {
  if (len < kMinHeaderPayload) return false;
  DeviceHeader h;
  h.adc_bits = p[0];
  h.signed_counts = (p[1] & 0x01) != 0;
  h.period_us = get_u32(p + 2);
  const std::size_t n = p[6];
  if (h.adc_bits < 1 || h.adc_bits > 16 || n < 1 || n > kMaxChannels) return false;
  std::size_t i = 7;
  const auto get_string = [&](std::string& s) {
    if (i >= len) return false;
    const std::size_t k = p[i++];
    if (i + k > len) return false;
    s.assign(reinterpret_cast<const char*>(p + i), k);
    i += k;
    return true;
  };
  if (!get_string(h.device) || !get_string(h.profile)) return false;
  h.channels.resize(n);
  for (auto& c : h.channels)
    if (!get_string(c) || c.empty()) return false;
  if (i != len) return false;
  out = std::move(h);
  return true;
}

bool decode_sample_payload(const std::uint8_t* p, std::size_t len, bool signed_counts, SampleRecord& out) {
  if (len < 10) return false;
  const std::size_t n = p[9];
  if (n < 1 || n > kMaxChannels || len != sample_payload_size(n)) return false;
  out.seq = get_u32(p);
  out.t_us = get_u32(p + 4);
  out.flags = p[8];
  out.n = static_cast<std::uint8_t>(n);
  const std::size_t mask_bytes = (n + 7) / 8;
  out.saturated = 0;
  for (std::size_t b = 0; b < mask_bytes; ++b) out.saturated |= static_cast<std::uint32_t>(p[10 + b]) << (8 * b);
  if (n < 32) out.saturated &= (1U << n) - 1U;
  const std::uint8_t* c = p + 10 + mask_bytes;
  for (std::size_t k = 0; k < n; ++k) {
    const auto w = static_cast<std::uint16_t>(c[2 * k] | (c[2 * k + 1] << 8));
    out.counts[k] = signed_counts ? static_cast<std::int32_t>(static_cast<std::int16_t>(w)) : static_cast<std::int32_t>(w);
  }
  return true;
}

SequenceTracker::Step SequenceTracker::feed(std::uint32_t seq, std::uint32_t t_us, std::uint32_t period_us) {
  Step s;
  if (!started_) {
    started_ = true;
    last_seq_ = seq;
    last_t_ = t_us;
    seq64_ = seq;
    t64_ = t_us;
    s.seq = seq64_;
    s.t_us = t64_;
    return s;
  }
  const std::uint32_t d = seq - last_seq_;  // modulo 2^32: wraps of the counter are forward steps
  if (d == 0) {
    s.duplicate = true;
    s.seq = seq64_;
    s.t_us = t64_;
    return s;
  }
  if (d > 0x80000000U) {  // backwards: the device was reset
    s.restart = true;
    seq64_ += 1;
    t64_ += period_us > 0 ? period_us : 1;
  } else {
    s.lost = d - 1;
    seq64_ += d;
    // The clock wraps too (every 71.6 min). Of the candidates dt + k 2^32, take the one nearest to what
    // d periods predict, so a long outage that wrapped the clock keeps the right time.
    const std::uint32_t dt = t_us - last_t_;
    std::int64_t step = dt;
    if (period_us > 0) {
      const double expect = static_cast<double>(d) * static_cast<double>(period_us);
      const double k = std::round((expect - static_cast<double>(dt)) / 4294967296.0);
      step += static_cast<std::int64_t>(k) * (std::int64_t{1} << 32);
    }
    t64_ += step;
  }
  last_seq_ = seq;
  last_t_ = t_us;
  s.seq = seq64_;
  s.t_us = t64_;
  return s;
}

void StreamDecoder::push(const std::uint8_t* data, std::size_t n) {
  if (pos_ > 4096 && pos_ * 2 > buf_.size()) {  // keep the buffer bounded without moving bytes per frame
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
  buf_.insert(buf_.end(), data, data + n);
  stats_.bytes += n;
}

void StreamDecoder::skip(std::size_t n, bool resync) {
  if (resync) {
    if (in_sync_) ++stats_.resyncs;
    in_sync_ = false;
    stats_.bytes_skipped += n;
  }
  pos_ += n;
}

void StreamDecoder::reset_stream() {
  stats_.bytes_skipped += buffered();
  buf_.clear();
  pos_ = 0;
}

bool StreamDecoder::parse_frame(std::uint8_t type, const std::uint8_t* p, std::size_t len, Message& out) {
  if (type == static_cast<std::uint8_t>(FrameType::header)) {
    if (!decode_header_payload(p, len, out.header)) return false;
    out.type = FrameType::header;
    header_ = out.header;
    have_header_ = true;
    return true;
  }
  if (!decode_sample_payload(p, len, have_header_ && header_.signed_counts, out.sample)) return false;
  out.type = FrameType::sample;
  return true;
}

bool StreamDecoder::next(Message& out) {
  for (;;) {
    const std::size_t avail = buf_.size() - pos_;
    const std::uint8_t* b = buf_.data() + pos_;
    if (avail < 1) return false;
    if (b[0] != kSync0 || (avail >= 2 && b[1] != kSync1)) {
      skip(1, true);
      continue;
    }
    if (avail < 5) return false;
    const std::uint8_t version = b[2], type = b[3];
    const std::size_t len = b[4];
    if (version == kProtocolVersion) {
      // Check what can be checked before waiting for the rest: a corrupt length must not stall the
      // stream for up to 255 bytes.
      const bool ok = (type == static_cast<std::uint8_t>(FrameType::sample) && valid_sample_length(len)) ||
                      (type == static_cast<std::uint8_t>(FrameType::header) && len >= kMinHeaderPayload);
      if (!ok) {
        ++stats_.bad_frames;
        skip(1, true);
        continue;
      }
    }
    if (avail < kFrameOverhead + len) return false;
    const std::uint16_t crc = crc16_ccitt_false(b + 2, 3 + len);
    const std::uint16_t wire = static_cast<std::uint16_t>(b[5 + len] | (b[6 + len] << 8));
    if (crc != wire) {
      ++stats_.crc_errors;
      skip(1, true);  // search again from inside this frame: the next frame may start there
      continue;
    }
    if (version != kProtocolVersion) {
      ++stats_.version_mismatches;
      skip(kFrameOverhead + len, false);
      continue;
    }
    if (!parse_frame(type, b + 5, len, out)) {
      ++stats_.bad_frames;
      skip(1, true);
      continue;
    }
    skip(kFrameOverhead + len, false);
    in_sync_ = true;
    if (out.type == FrameType::header) {
      ++stats_.header_frames;
      ++stats_.frames;
      return true;
    }
    out.step = tracker_.feed(out.sample.seq, out.sample.t_us, have_header_ ? header_.period_us : 0);
    if (out.step.duplicate) {
      ++stats_.duplicates;
      continue;
    }
    if (out.step.restart) ++stats_.restarts;
    if (out.step.lost > 0) {
      ++stats_.sequence_gaps;
      stats_.lost_frames += out.step.lost;
    }
    ++stats_.sample_frames;
    ++stats_.frames;
    return true;
  }
}

}  // namespace memsnav::serial
