#include <gtest/gtest.h>

#include <array>
#include <stdexcept>

#include "memsnav/core/iio_scan.hpp"

namespace memsnav {
namespace {

TEST(IioScanType, ParsesTheKernelSpellings) {
  const auto a = parse_iio_scan_type("le:s12/16>>4\n");
  EXPECT_FALSE(a.big_endian);
  EXPECT_TRUE(a.is_signed);
  EXPECT_EQ(a.bits, 12U);
  EXPECT_EQ(a.storage_bits, 16U);
  EXPECT_EQ(a.shift, 4U);
  EXPECT_EQ(a.repeat, 1U);
  EXPECT_EQ(iio_scan_type_text(a), "le:s12/16>>4");
  const auto b = parse_iio_scan_type("be:u24/32X3>>0");
  EXPECT_TRUE(b.big_endian);
  EXPECT_FALSE(b.is_signed);
  EXPECT_EQ(b.repeat, 3U);
  EXPECT_EQ(b.bytes(), 12U);
  EXPECT_EQ(iio_scan_type_text(b), "be:u24/32X3>>0");
  EXPECT_EQ(parse_iio_scan_type("le:s64/64>>0").bits, 64U);
}

TEST(IioScanType, RefusesMalformedTypes) {
  for (const char* bad : {"", "xe:s12/16>>4", "le:x12/16>>4", "le:s12/16", "le:s12/12>>0", "le:s14/16>>4",
                          "le:s0/16>>0", "le:s12/16>>4junk", "le:s/16>>0", "le:s12/16X0>>0"}) {
    EXPECT_THROW(parse_iio_scan_type(bad), std::invalid_argument) << bad;
  }
}

TEST(IioScanDecode, ShiftMaskSignAndByteOrder) {
  // ADS1015 through its IIO driver: le:s12/16>>4. -5 in 12 bits, shifted by 4, little-endian.
  const auto t = parse_iio_scan_type("le:s12/16>>4");
  const std::uint16_t word = static_cast<std::uint16_t>((-5 & 0xfff) << 4) | 0x7;  // low nibble: noise bits
  const std::array<std::uint8_t, 2> le{static_cast<std::uint8_t>(word & 0xff), static_cast<std::uint8_t>(word >> 8)};
  EXPECT_EQ(iio_scan_decode(t, le.data()), -5);
  const auto u = parse_iio_scan_type("be:u10/16>>0");  // MCP3008-style 10-bit, big-endian
  const std::array<std::uint8_t, 2> be{0xfe, 0xff};    // upper bits above 10 are masked off
  EXPECT_EQ(iio_scan_decode(u, be.data()), 0x2ff);
  const auto ts = parse_iio_scan_type("le:s64/64>>0");
  const std::int64_t want = -1234567890123LL;
  std::array<std::uint8_t, 8> b8{};
  for (int i = 0; i < 8; ++i) b8[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(want) >> (8 * i));
  EXPECT_EQ(iio_scan_decode(ts, b8.data()), want);
  EXPECT_EQ(iio_scan_min(t), -2048);
  EXPECT_EQ(iio_scan_max(t), 2047);
  EXPECT_EQ(iio_scan_max(u), 1023);
  EXPECT_EQ(iio_scan_min(u), 0);
}

TEST(IioScanOffsets, AlignsEachChannelAndPadsTheScan) {
  // Three 16-bit channels and the 64-bit timestamp: 0, 2, 4, then 8; scan 16 bytes.
  const std::vector<IioScanType> t{parse_iio_scan_type("le:s12/16>>4"), parse_iio_scan_type("le:s12/16>>4"),
                                   parse_iio_scan_type("le:s12/16>>4"), parse_iio_scan_type("le:s64/64>>0")};
  std::size_t bytes = 0;
  EXPECT_EQ(iio_scan_offsets(t, bytes), (std::vector<std::size_t>{0, 2, 4, 8}));
  EXPECT_EQ(bytes, 16U);
  const std::vector<IioScanType> odd{parse_iio_scan_type("le:u8/8>>0"), parse_iio_scan_type("le:s24/32>>0"),
                                     parse_iio_scan_type("le:u8/8>>0")};
  EXPECT_EQ(iio_scan_offsets(odd, bytes), (std::vector<std::size_t>{0, 4, 8}));
  EXPECT_EQ(bytes, 12U);
}

}  // namespace
}  // namespace memsnav
