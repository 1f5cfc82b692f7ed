// The serial line protocol (docs/serial-protocol.md): the worked example of the doc byte for byte,
// split reads at every byte boundary, corruption and dropped bytes at every position, garbage, wraps
// of the sequence counter and of the microcontroller clock, restarts and duplicates.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "memsnav/core/serial_protocol.hpp"

using namespace memsnav::serial;

namespace {

using Bytes = std::vector<std::uint8_t>;

// docs/serial-protocol.md, "Worked example" (keep the two in step).
const Bytes kExampleHeader = {
    0xA5, 0x5A, 0x01, 0x01, 0x40, 0x0A, 0x00, 0x10, 0x27, 0x00, 0x00, 0x03, 0x03, 0x75, 0x6E, 0x6F,
    0x0C, 0x74, 0x65, 0x73, 0x74, 0x62, 0x65, 0x64, 0x2D, 0x32, 0x30, 0x30, 0x37, 0x0C, 0x61, 0x63,
    0x63, 0x5F, 0x78, 0x5F, 0x63, 0x6F, 0x75, 0x6E, 0x74, 0x73, 0x0C, 0x61, 0x63, 0x63, 0x5F, 0x79,
    0x5F, 0x63, 0x6F, 0x75, 0x6E, 0x74, 0x73, 0x0D, 0x67, 0x79, 0x72, 0x6F, 0x5F, 0x7A, 0x5F, 0x63,
    0x6F, 0x75, 0x6E, 0x74, 0x73, 0x7F, 0x05};
const Bytes kExampleSample1 = {0xA5, 0x5A, 0x01, 0x02, 0x11, 0xFF, 0xFF, 0xFF, 0xFF, 0x78, 0xEC, 0xFF,
                               0xFF, 0x00, 0x03, 0x04, 0x00, 0x02, 0xF2, 0x01, 0xFF, 0x03, 0x28, 0x6E};
const Bytes kExampleSample2 = {0xA5, 0x5A, 0x01, 0x02, 0x11, 0x00, 0x00, 0x00, 0x00, 0x88, 0x13, 0x00,
                               0x00, 0x00, 0x03, 0x00, 0x01, 0x02, 0xF1, 0x01, 0x63, 0x02, 0x4B, 0x88};

DeviceHeader three_channels(std::uint32_t period_us = 10000) {
  DeviceHeader h;
  h.adc_bits = 10;
  h.period_us = period_us;
  h.device = "uno";
  h.profile = "testbed-2007";
  h.channels = {"acc_x_counts", "acc_y_counts", "gyro_z_counts"};
  return h;
}

SampleRecord sample(std::uint32_t seq, std::uint32_t t_us, std::int32_t base = 500) {
  SampleRecord s;
  s.seq = seq;
  s.t_us = t_us;
  s.n = 3;
  s.counts[0] = base;
  s.counts[1] = base + 1;
  s.counts[2] = static_cast<std::int32_t>((seq * 7U) % 1024U);
  return s;
}

// A header then `n` samples (seq from first_seq, 10 ms apart); `starts` gets each frame's offset.
Bytes stream(std::size_t n, std::uint32_t first_seq = 0, std::vector<std::size_t>* starts = nullptr,
             std::uint32_t first_t = 0) {
  Bytes out;
  encode_header(three_channels(), out);
  for (std::size_t i = 0; i < n; ++i) {
    if (starts) starts->push_back(out.size());
    encode_sample(sample(first_seq + static_cast<std::uint32_t>(i), first_t + static_cast<std::uint32_t>(i) * 10000U),
                  false, out);
  }
  return out;
}

std::vector<Message> decode_all(StreamDecoder& d, const Bytes& b, std::size_t chunk = 0) {
  std::vector<Message> out;
  Message m;
  if (chunk == 0) chunk = b.size();
  for (std::size_t i = 0; i < b.size(); i += chunk) {
    d.push(b.data() + i, std::min(chunk, b.size() - i));
    while (d.next(m)) out.push_back(m);
  }
  return out;
}

std::vector<std::uint64_t> sample_seqs(const std::vector<Message>& ms) {
  std::vector<std::uint64_t> s;
  for (const auto& m : ms)
    if (m.type == FrameType::sample) s.push_back(m.step.seq);
  return s;
}

}  // namespace

TEST(SerialProtocol, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16_ccitt_false(reinterpret_cast<const std::uint8_t*>(s), 9), 0x29B1);
}

TEST(SerialProtocol, WorkedExampleOfTheDocDecodesExactly) {
  StreamDecoder d;
  Bytes all = kExampleHeader;
  all.insert(all.end(), kExampleSample1.begin(), kExampleSample1.end());
  all.insert(all.end(), kExampleSample2.begin(), kExampleSample2.end());
  const auto ms = decode_all(d, all);
  ASSERT_EQ(ms.size(), 3U);
  ASSERT_EQ(ms[0].type, FrameType::header);
  EXPECT_EQ(ms[0].header, three_channels());
  ASSERT_EQ(ms[1].type, FrameType::sample);
  EXPECT_EQ(ms[1].sample.seq, 0xFFFFFFFFU);
  EXPECT_EQ(ms[1].sample.t_us, 0xFFFFEC78U);
  EXPECT_EQ(ms[1].sample.n, 3);
  EXPECT_EQ(ms[1].sample.counts[0], 512);
  EXPECT_EQ(ms[1].sample.counts[1], 498);
  EXPECT_EQ(ms[1].sample.counts[2], 1023);
  EXPECT_EQ(ms[1].sample.saturated, 0x4U);
  EXPECT_EQ(ms[2].sample.seq, 0U);
  EXPECT_EQ(ms[2].sample.counts[2], 611);
  // Both counters wrap between the two samples: one step of 1 frame and 10 ms.
  EXPECT_EQ(ms[2].step.seq, ms[1].step.seq + 1);
  EXPECT_EQ(ms[2].step.t_us - ms[1].step.t_us, 10000);
  EXPECT_EQ(ms[2].step.lost, 0U);
  EXPECT_EQ(d.stats().crc_errors, 0U);
  EXPECT_EQ(d.stats().bytes_skipped, 0U);
  // And the encoder writes exactly these bytes.
  Bytes enc;
  encode_header(three_channels(), enc);
  EXPECT_EQ(enc, kExampleHeader);
  enc.clear();
  SampleRecord s1 = ms[1].sample;
  encode_sample(s1, false, enc);
  EXPECT_EQ(enc, kExampleSample1);
}

TEST(SerialProtocol, SplitReadsAtEveryByteBoundary) {
  const Bytes b = stream(4);
  for (std::size_t k = 0; k <= b.size(); ++k) {
    StreamDecoder d;
    std::vector<Message> ms;
    Message m;
    d.push(b.data(), k);
    while (d.next(m)) ms.push_back(m);
    d.push(b.data() + k, b.size() - k);
    while (d.next(m)) ms.push_back(m);
    ASSERT_EQ(ms.size(), 5U) << "split at " << k;
    EXPECT_EQ(sample_seqs(ms), (std::vector<std::uint64_t>{0, 1, 2, 3})) << "split at " << k;
    EXPECT_EQ(d.stats().bytes_skipped, 0U);
    EXPECT_EQ(d.stats().resyncs, 0U);
  }
  StreamDecoder one;
  EXPECT_EQ(decode_all(one, b, 1).size(), 5U);  // byte by byte
}

TEST(SerialProtocol, CorruptByteAtEveryPositionLosesOnlyThatFrame) {
  std::vector<std::size_t> starts;
  const Bytes clean = stream(5, 100, &starts);
  const std::size_t first = starts[2], last = starts[3];  // corrupt sample seq 102
  for (std::size_t pos = first; pos < last; ++pos) {
    for (const int mask : {0x01, 0x80, 0xFF}) {
      Bytes b = clean;
      b[pos] = static_cast<std::uint8_t>(b[pos] ^ mask);
      StreamDecoder d;
      const auto seqs = sample_seqs(decode_all(d, b, 7));
      EXPECT_EQ(seqs, (std::vector<std::uint64_t>{100, 101, 103, 104})) << "byte " << pos - first;
      EXPECT_EQ(d.stats().lost_frames, 1U);
      EXPECT_EQ(d.stats().sequence_gaps, 1U);
      EXPECT_GE(d.stats().crc_errors + d.stats().bad_frames + d.stats().resyncs, 1U);
      EXPECT_EQ(d.stats().resyncs, 1U) << "byte " << pos - first;
    }
  }
}

TEST(SerialProtocol, DroppedByteAtEveryPositionLosesOnlyThatFrame) {
  std::vector<std::size_t> starts;
  const Bytes clean = stream(5, 7, &starts);
  for (std::size_t pos = starts[1]; pos < starts[2]; ++pos) {
    Bytes b = clean;
    b.erase(b.begin() + static_cast<std::ptrdiff_t>(pos));
    StreamDecoder d;
    const auto seqs = sample_seqs(decode_all(d, b, 5));
    EXPECT_EQ(seqs, (std::vector<std::uint64_t>{7, 9, 10, 11})) << "dropped byte " << pos - starts[1];
    EXPECT_EQ(d.stats().lost_frames, 1U);
    EXPECT_EQ(d.stats().resyncs, 1U);
  }
}

TEST(SerialProtocol, GarbageBeforeAndBetweenFramesIsSkipped) {
  std::mt19937 rng(3);
  Bytes garbage(300);
  for (auto& x : garbage) x = static_cast<std::uint8_t>(rng());
  garbage[10] = kSync0;  // false syncs inside the garbage
  garbage[11] = kSync1;
  garbage[100] = kSync0;
  Bytes b = garbage;
  const Bytes s = stream(3);
  b.insert(b.end(), s.begin(), s.end());
  b.insert(b.end(), garbage.begin(), garbage.begin() + 50);
  // A false sync in the garbage may claim up to 255 bytes of payload: the decoder waits for them before
  // its CRC fails (a live stream goes on), so the stream continues for more than a maximal frame.
  Bytes more;
  for (std::uint32_t k = 3; k < 16; ++k) encode_sample(sample(k, k * 10000U), false, more);
  b.insert(b.end(), more.begin(), more.end());
  StreamDecoder d;
  const auto ms = decode_all(d, b, 13);
  std::vector<std::uint64_t> want;
  for (std::uint64_t k = 0; k < 16; ++k) want.push_back(k);
  EXPECT_EQ(sample_seqs(ms), want);
  EXPECT_EQ(d.stats().bytes_skipped, 350U);
  EXPECT_EQ(d.stats().resyncs, 2U);
  EXPECT_EQ(d.stats().lost_frames, 0U);
  EXPECT_EQ(d.stats().header_frames, 1U);
}

TEST(SerialProtocol, SequenceJumpCountsLostFramesAcrossTheWrap) {
  Bytes b;
  encode_header(three_channels(), b);
  encode_sample(sample(0xFFFFFFFDU, 0), false, b);
  encode_sample(sample(0xFFFFFFFEU, 10000), false, b);
  encode_sample(sample(2U, 50000), false, b);  // 0xFFFFFFFF, 0, 1 lost
  StreamDecoder d;
  const auto ms = decode_all(d, b);
  const auto seqs = sample_seqs(ms);
  ASSERT_EQ(seqs.size(), 3U);
  EXPECT_EQ(seqs[2] - seqs[1], 4U);
  EXPECT_EQ(ms.back().step.lost, 3U);
  EXPECT_EQ(d.stats().lost_frames, 3U);
  EXPECT_EQ(d.stats().sequence_gaps, 1U);
  EXPECT_EQ(ms.back().step.t_us - ms[2].step.t_us, 40000);
}

TEST(SerialProtocol, ClockWrapKeepsTimeIncreasing) {
  const std::uint32_t t0 = 0xFFFFFFFFU - 25000U;
  const Bytes b = stream(6, 0, nullptr, t0);
  StreamDecoder d;
  const auto ms = decode_all(d, b);
  std::int64_t last = -1;
  for (const auto& m : ms) {
    if (m.type != FrameType::sample) continue;
    if (last >= 0) {
      EXPECT_EQ(m.step.t_us - last, 10000);
    }
    last = m.step.t_us;
  }
  EXPECT_GT(last, std::int64_t{0xFFFFFFFF});
}

TEST(SerialProtocol, LongOutageThatWrapsTheClockUsesThePeriod) {
  SequenceTracker t;
  t.feed(10, 1000, 10000);
  // 500000 frames of 10 ms = 5000 s later: the 32-bit clock wrapped once in between.
  const std::uint64_t frames = 500000;
  const std::uint64_t later = 1000 + frames * 10000;
  const auto s = t.feed(10 + static_cast<std::uint32_t>(frames), static_cast<std::uint32_t>(later & 0xFFFFFFFFU), 10000);
  EXPECT_EQ(s.lost, frames - 1);
  EXPECT_EQ(s.t_us, static_cast<std::int64_t>(later));
}

TEST(SerialProtocol, RestartAndDuplicate) {
  Bytes b;
  encode_header(three_channels(), b);
  encode_sample(sample(1000, 5000000), false, b);
  encode_sample(sample(1000, 5000000), false, b);  // repeated: ignored
  encode_sample(sample(0, 0), false, b);           // device reset
  encode_sample(sample(1, 10000), false, b);
  StreamDecoder d;
  const auto ms = decode_all(d, b);
  const auto seqs = sample_seqs(ms);
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{1000, 1001, 1002}));
  EXPECT_EQ(d.stats().duplicates, 1U);
  EXPECT_EQ(d.stats().restarts, 1U);
  EXPECT_EQ(d.stats().lost_frames, 0U);
  std::int64_t last = -1;
  for (const auto& m : ms)
    if (m.type == FrameType::sample) {
      EXPECT_GT(m.step.t_us, last);
      last = m.step.t_us;
    }
}

TEST(SerialProtocol, OtherVersionIsSkippedWholeAndResetDropsPartialBytes) {
  Bytes b = stream(1);
  Bytes v2 = {kSync0, kSync1, 0x02, 0x07, 0x01, 0x33};
  const std::uint16_t crc = crc16_ccitt_false(v2.data() + 2, 4);
  v2.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  v2.push_back(static_cast<std::uint8_t>(crc >> 8));
  b.insert(b.end(), v2.begin(), v2.end());
  encode_sample(sample(1, 10000), false, b);
  StreamDecoder d;
  EXPECT_EQ(sample_seqs(decode_all(d, b)), (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(d.stats().version_mismatches, 1U);
  EXPECT_EQ(d.stats().bytes_skipped, 0U);

  Bytes part;
  encode_sample(sample(2, 20000), false, part);
  d.push(part.data(), 9);
  Message m;
  EXPECT_FALSE(d.next(m));
  EXPECT_EQ(d.buffered(), 9U);
  d.reset_stream();
  EXPECT_EQ(d.buffered(), 0U);
  EXPECT_EQ(d.stats().bytes_skipped, 9U);
  Bytes after;
  encode_sample(sample(5, 50000), false, after);
  d.push(after.data(), after.size());
  ASSERT_TRUE(d.next(m));
  EXPECT_EQ(m.step.lost, 3U);  // 2, 3, 4: lost while "disconnected"
}

TEST(SerialProtocol, SignedCountsAndManyChannels) {
  DeviceHeader h = three_channels();
  h.signed_counts = true;
  h.adc_bits = 16;
  h.channels.clear();
  for (int i = 0; i < 20; ++i) h.channels.push_back("c" + std::to_string(i) + "_counts");
  Bytes b;
  encode_header(h, b);
  SampleRecord s;
  s.n = 20;
  for (std::size_t i = 0; i < 20; ++i) s.counts[i] = -32768 + static_cast<std::int32_t>(i) * 3000;
  s.saturated = (1U << 0) | (1U << 19);
  encode_sample(s, true, b);
  StreamDecoder d;
  const auto ms = decode_all(d, b, 3);
  ASSERT_EQ(ms.size(), 2U);
  EXPECT_EQ(ms[0].header, h);
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ(ms[1].sample.counts[i], s.counts[i]);
  EXPECT_EQ(ms[1].sample.saturated, s.saturated);
}

TEST(SerialProtocol, EncoderRefusesImpossibleRecords) {
  Bytes b;
  DeviceHeader h = three_channels();
  h.adc_bits = 17;
  EXPECT_THROW(encode_header(h, b), std::invalid_argument);
  h = three_channels();
  h.channels.clear();
  EXPECT_THROW(encode_header(h, b), std::invalid_argument);
  h = three_channels();
  h.channels.assign(30, std::string(12, 'x'));  // over 255 bytes of payload
  EXPECT_THROW(encode_header(h, b), std::invalid_argument);
  SampleRecord s = sample(0, 0);
  s.counts[0] = 70000;
  EXPECT_THROW(encode_sample(s, false, b), std::invalid_argument);
  s.counts[0] = -1;
  EXPECT_THROW(encode_sample(s, false, b), std::invalid_argument);
  s.n = 0;
  EXPECT_THROW(encode_sample(s, false, b), std::invalid_argument);
  EXPECT_TRUE(b.empty());
}
