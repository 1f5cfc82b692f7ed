#pragma once
// The memsnav serial line protocol, version 1 (docs/serial-protocol.md): frames a microcontroller that
// samples the ADC sends to the host. Pure encoder and incremental decoder: no I/O, no clocks, so the
// same code is unit-tested byte by byte, used by the serial source and by the simulated microcontroller.
//
// Frame:  A5 5A | version | type | length L | payload (L bytes) | CRC-16/CCITT-FALSE (2 bytes, LE)
// The CRC covers version..payload. Multi-byte fields are little-endian.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace memsnav::serial {

inline constexpr std::uint8_t kSync0 = 0xA5;
inline constexpr std::uint8_t kSync1 = 0x5A;
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kMaxChannels = 32;   ///< channels per sample frame (Frame::saturated is 32 bits)
inline constexpr std::size_t kFrameOverhead = 7;  ///< sync 2 + version + type + length + CRC 2, bytes
inline constexpr std::size_t kMaxPayload = 255;

enum class FrameType : std::uint8_t {
  header = 0x01,  ///< device metadata: ADC bits, nominal period, channel names
  sample = 0x02,  ///< one sample of every channel
};

/// Sample-frame flag bits.
inline constexpr std::uint8_t kFlagOverrun = 0x01;  ///< the microcontroller missed this sample's deadline

/// Header (metadata) frame: what the host needs to know the layout. Sent at boot and periodically.
struct DeviceHeader {
  int adc_bits = 10;               ///< ADC resolution, 1..16 bits
  bool signed_counts = false;      ///< counts are int16 (two's complement), else uint16
  std::uint32_t period_us = 0;     ///< nominal sample period, microseconds (0 = unknown)
  std::string device;              ///< device/firmware name, at most 255 bytes
  std::string profile;             ///< sensor profile name ("" = not given by the device)
  std::vector<std::string> channels;  ///< channel names (1..kMaxChannels), e.g. "acc_x_counts"
  bool operator==(const DeviceHeader&) const = default;
};

/// One sample frame as on the wire.
struct SampleRecord {
  std::uint32_t seq = 0;        ///< device frame counter, +1 per sample, wraps at 2^32
  std::uint32_t t_us = 0;       ///< device clock at the sample, microseconds, wraps at 2^32 (71.6 min)
  std::uint8_t flags = 0;       ///< kFlag* bits
  std::uint32_t saturated = 0;  ///< bit i: channel i saturated (at a rail of the ADC)
  std::uint8_t n = 0;           ///< channels, 1..kMaxChannels
  std::array<std::int32_t, kMaxChannels> counts{};  ///< ADC counts of channels 0..n-1
};

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor; check("123456789") =
/// 0x29B1). `crc` continues a running value.
std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

/// Payload length of a sample frame with n channels, bytes.
constexpr std::size_t sample_payload_size(std::size_t n) { return 10 + (n + 7) / 8 + 2 * n; }

/// Append the encoded frame to `out`. Throw std::invalid_argument for an impossible record (0 or more
/// than kMaxChannels channels, counts outside uint16/int16, names too long for one frame).
void encode_header(const DeviceHeader& h, std::vector<std::uint8_t>& out);
void encode_sample(const SampleRecord& s, bool signed_counts, std::vector<std::uint8_t>& out);

/// Unwraps the 32-bit device counter and clock into 64-bit values and counts lost frames.
/// A forward step of the counter of k > 1 means k - 1 lost frames; a step back (more than 2^31
/// forward) means the device restarted: counted, and the 64-bit values continue from the last ones.
class SequenceTracker {
 public:
  struct Step {
    std::uint64_t seq = 0;     ///< unwrapped counter (first frame: its own counter value)
    std::int64_t t_us = 0;     ///< unwrapped clock, microseconds (first frame: its own clock value)
    std::uint64_t lost = 0;    ///< frames lost just before this one
    bool restart = false;      ///< the device counter went backwards
    bool duplicate = false;    ///< same counter as the previous frame (the frame should be ignored)
  };
  /// period_us: nominal period, used to place the first frame after a restart (0: 1 us later).
  Step feed(std::uint32_t seq, std::uint32_t t_us, std::uint32_t period_us);
  bool started() const { return started_; }

 private:
  bool started_ = false;
  std::uint32_t last_seq_ = 0, last_t_ = 0;
  std::uint64_t seq64_ = 0;
  std::int64_t t64_ = 0;
};

/// Counters of a decoder since it was made.
struct DecoderStats {
  std::uint64_t bytes = 0;           ///< bytes pushed
  std::uint64_t frames = 0;          ///< valid frames (header + sample)
  std::uint64_t header_frames = 0;
  std::uint64_t sample_frames = 0;   ///< valid sample frames delivered (duplicates not counted)
  std::uint64_t crc_errors = 0;      ///< frames whose CRC did not match
  std::uint64_t bad_frames = 0;      ///< CRC right but content invalid (unknown type, bad length or header)
  std::uint64_t version_mismatches = 0;  ///< frames of another protocol version (skipped)
  std::uint64_t resyncs = 0;         ///< times the decoder searched for the next sync after an error
  std::uint64_t bytes_skipped = 0;   ///< bytes discarded while searching for sync
  std::uint64_t lost_frames = 0;     ///< frames missing from the sequence (sum of jumps - 1)
  std::uint64_t sequence_gaps = 0;   ///< jumps of the sequence counter
  std::uint64_t restarts = 0;        ///< device counter went backwards (device reset)
  std::uint64_t duplicates = 0;      ///< repeated counter values (ignored)
};

/// One decoded message.
struct Message {
  FrameType type = FrameType::sample;
  DeviceHeader header;                  ///< valid for type == header
  SampleRecord sample;                  ///< valid for type == sample
  SequenceTracker::Step step;           ///< unwrapped counter/clock of a sample
};

/// Incremental decoder of a byte stream: push() any number of bytes (split anywhere), then call
/// next() until it returns false. After a CRC error or an invalid frame it searches again from the
/// byte after the bad frame's sync, so a frame that starts inside a damaged one is still found.
class StreamDecoder {
 public:
  void push(const std::uint8_t* data, std::size_t n);
  /// Decode the next complete frame into `out`; false when more bytes are needed.
  bool next(Message& out);
  /// Forget buffered bytes (after a reconnect: they belong to a stream that ended). They count as
  /// skipped; the sequence tracker is kept, so frames lost while disconnected are counted.
  void reset_stream();
  const DecoderStats& stats() const { return stats_; }
  /// Header of the last valid header frame (signed_counts and period_us decode the samples).
  const DeviceHeader* header() const { return have_header_ ? &header_ : nullptr; }
  /// Bytes buffered but not yet decoded.
  std::size_t buffered() const { return buf_.size() - pos_; }

 private:
  void skip(std::size_t n, bool resync);
  bool parse_frame(std::uint8_t type, const std::uint8_t* p, std::size_t len, Message& out);
  std::vector<std::uint8_t> buf_;
  std::size_t pos_ = 0;   ///< first undecoded byte in buf_
  bool in_sync_ = true;   ///< false while searching after an error (one resync per search)
  DecoderStats stats_;
  DeviceHeader header_;
  bool have_header_ = false;
  SequenceTracker tracker_;
};

/// Parse a header payload. False when malformed (the decoder counts it as a bad frame).
bool decode_header_payload(const std::uint8_t* p, std::size_t len, DeviceHeader& out);
/// Parse a sample payload. False when malformed.
bool decode_sample_payload(const std::uint8_t* p, std::size_t len, bool signed_counts, SampleRecord& out);

}  // namespace memsnav::serial
