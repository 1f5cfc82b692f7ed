// The fast reading path (LineReader blocks, xz stage, TableReader one-pass rows) against the strict
// field-by-field rules it must reproduce, and the bad-input cases of issue 12 that live in the reader.
#include <gtest/gtest.h>
#include <lzma.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/line_reader.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/table_reader.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
fs::path scratch() {
  static const fs::path dir = [] {
    auto d = fs::temp_directory_path() / ("memsnav_reader_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}
fs::path scratch_file(const std::string& name, const std::string& content) {
  const auto p = scratch() / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}
std::string xz_compress(const std::string& text) {
  std::string out(lzma_stream_buffer_bound(text.size()), '\0');
  std::size_t pos = 0;
  const auto r = lzma_easy_buffer_encode(1, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const uint8_t*>(text.data()),
                                         text.size(), reinterpret_cast<uint8_t*>(out.data()), &pos, out.size());
  EXPECT_EQ(r, LZMA_OK);
  out.resize(pos);
  return out;
}
// A two-column table with many rows: "i,i*0.25\n".
std::string counting_table(std::size_t rows) {
  std::string s = "i,q\n";
  for (std::size_t i = 0; i < rows; ++i) s += std::to_string(i) + "," + std::to_string(static_cast<double>(i) * 0.25) + "\n";
  return s;
}
}  // namespace

// Every token either parses to the same value through the one-pass row parser as through
// parse_double, or both reject it with the same message. Covers signs, exponents, range, inf/nan.
TEST(FastReader, RowParserMatchesStrictParser) {
  const std::vector<std::string> toks = {"1", "-1", "+1", "1.", ".5", "-.5", "+-1", "1e5", "1E+5", "1e", "1e+", "0x10",
                                         "1e400", "-1e400", "1e-400", "4e-320", "2.2250738585072014e-308", "nan",
                                         "-inf", "infinity", "1_0", "--1", "-", "+", "e5", "1.2.3", "0001", "1d5",
                                         ".", "0e500", "0.0e-999", "1.8e308", "1.7976931348623157e308",
                                         "123456789012345678901234567890", "0.1000000000000000055511151231257827"};
  for (const char delim : {',', ';', '\t', ' '}) {
    for (const auto& tok : toks) {
      const std::string d(1, delim);
      const auto p = scratch_file("tok.txt", "a" + d + "b\n7" + d + " " + tok + " \n");
      io::TableOptions opt;
      opt.delimiter = delim;
      opt.header = true;
      io::TableReader r(p, opt);
      std::vector<double> row;
      std::string strict_error, fast_error;
      double strict = 0;
      try {
        strict = io::parse_double(tok, r.file(), 2, "b");
      } catch (const InputError& e) {
        strict_error = e.what();
      }
      try {
        ASSERT_TRUE(r.next(row));
      } catch (const InputError& e) {
        fast_error = e.what();
      }
      EXPECT_EQ(fast_error, strict_error) << "token '" << tok << "' delimiter '" << delim << "'";
      if (strict_error.empty()) {
        EXPECT_EQ(row[0], 7.0);
        EXPECT_EQ(row[1], strict) << tok;
        EXPECT_EQ(std::signbit(row[1]), std::signbit(strict)) << tok;
      }
    }
  }
}

// The plain-decimal path of the row parser (digits, one '.', no exponent) gives the correctly rounded
// double: the same bits as strtod, for every length around the 8-digit blocks and the 2^53 / 19-digit /
// 22-fraction-digit limits where it hands over to fast_float.
TEST(FastReader, PlainDecimalsAreCorrectlyRounded) {
  std::mt19937_64 eng(11);
  std::uniform_int_distribution<int> len(0, 24), digit(0, 9), coin(0, 3);
  std::size_t checked = 0;
  for (int k = 0; k < 200000; ++k) {
    std::string tok;
    if (coin(eng) == 0) tok += '-';
    const int a = len(eng), b = len(eng);
    for (int i = 0; i < a; ++i) tok += static_cast<char>('0' + digit(eng));
    if (b > 0 || coin(eng) == 0) tok += '.';
    for (int i = 0; i < b; ++i) tok += static_cast<char>('0' + digit(eng));
    if (a + b == 0) continue;
    // In a line with room after it (the 8-byte loads) and at the very end of the line.
    for (const std::string& line : {tok, tok + "   "}) {
      double v = 0.0;
      ASSERT_TRUE(io::parse_row_fast(line, ',', &v, 1)) << tok;
      const double ref = std::strtod(tok.c_str(), nullptr);
      ASSERT_EQ(std::memcmp(&v, &ref, sizeof v), 0) << tok << ": " << v << " vs " << ref;
      ++checked;
    }
  }
  EXPECT_GT(checked, 300000U);
  double v = 0.0;
  ASSERT_TRUE(io::parse_row_fast("9007199254740993", ' ', &v, 1));  // 2^53 + 1: not exact, fast_float rounds
  EXPECT_EQ(v, 9007199254740992.0);
  ASSERT_TRUE(io::parse_row_fast("0.308726952,", ',', &v, 1) == false);  // a second, empty field
}

TEST(FastReader, OutOfRangeIsNamed) {
  EXPECT_THROW(
      try { io::parse_double("1e400", "f", 1, "x"); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
        throw;
      },
      InputError);
  EXPECT_EQ(io::parse_double("4e-320", "f", 1, "x"), 4e-320);  // subnormal, in range
}

TEST(FastReader, MalformedRowsStillRejected) {
  for (const std::string row : {"1,2,3", "1", "1,,", "1 2,3", "1,2 3", ",1"}) {
    const auto p = scratch_file("bad.csv", "a,b\n" + row + "\n");
    io::TableReader r(p);
    std::vector<double> v;
    EXPECT_THROW(r.next(v), InputError) << row;
  }
  const auto p = scratch_file("short.csv", "a,b,c\n1,2\n");
  io::TableOptions opt;
  opt.allow_short_rows = true;
  io::TableReader r(p, opt);
  std::vector<double> v;
  ASSERT_TRUE(r.next(v));
  EXPECT_EQ(v[1], 2.0);
  EXPECT_TRUE(std::isnan(v[2]));
}

TEST(FastReader, ByteOrderMarkIsSkipped) {
  const auto p = scratch_file("bom.csv", "\xEF\xBB\xBFt_s,gyro_z_dps\n0,1.5\n");
  io::TableReader r(p);
  ASSERT_EQ(r.columns().size(), 2U);
  EXPECT_EQ(r.columns()[0], "t_s");
  std::vector<double> row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row[1], 1.5);
  // Without a header the BOM must not spoil the first number either.
  const auto q = scratch_file("bom.txt", "\xEF\xBB\xBF" "3.25\n4\n");
  io::TableReader rq(q);
  EXPECT_FALSE(rq.has_header());
  ASSERT_TRUE(rq.next(row));
  EXPECT_EQ(row[0], 3.25);
}

TEST(FastReader, DirectoryIsNamed) {
  const auto d = scratch() / "a_dir.csv";
  fs::create_directories(d);
  try {
    io::TableReader r(d);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), d.string() + ": is a directory");
    EXPECT_EQ(e.file(), d.string());
  }
}

TEST(FastReader, BinaryGarbageIsEscapedAndCut) {
  std::string junk = "1\x01\x02\x1b[31m";
  for (int i = 0; i < 100; ++i) junk += static_cast<char>(0x80 + i);
  const auto p = scratch_file("junk.csv", "a,b\n0," + junk + "\n");
  io::TableReader r(p);
  std::vector<double> row;
  try {
    r.next(row);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("1\\x01\\x02\\x1b[31m\\x80"), std::string::npos) << msg;
    EXPECT_NE(msg.find("...'"), std::string::npos) << msg;
    for (const char c : msg) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "raw byte in: " << msg;
    EXPECT_LT(msg.size(), p.string().size() + 200);
  }
  EXPECT_EQ(io::shown_excerpt("ab\\c", 40), "ab\\x5cc");
  EXPECT_EQ(io::shown_excerpt(std::string(41, 'x'), 40), std::string(40, 'x') + "...");
}

TEST(FastReader, LinesSpanningBlocksAndVeryLongLines) {
  // A 3 MiB comment line (longer than a read block) and a CRLF file with no final newline.
  std::string text = "a\r\n# " + std::string(3 << 20, 'z') + "\r\n";
  const std::size_t n = 300000;  // ~2.5 MB of rows: many block boundaries fall inside a line
  for (std::size_t i = 0; i < n; ++i) text += std::to_string(i) + ".5\r\n";
  text += "-1";
  const auto p = scratch_file("long.txt", text);
  io::TableReader r(p);
  std::vector<double> row;
  std::size_t rows = 0;
  while (r.next(row)) {
    if (rows < n) {
      ASSERT_EQ(row[0], static_cast<double>(rows) + 0.5) << rows;
    }
    ++rows;
  }
  EXPECT_EQ(rows, n + 1);
  EXPECT_EQ(row[0], -1.0);
  EXPECT_EQ(r.line_number(), n + 3);
}

TEST(FastReader, BatchRowsMatchSingleRows) {
  const auto p = scratch_file("batch.csv", counting_table(10007));
  io::TableReader single(p), batch(p);
  std::vector<double> row, block(2 * 1000);
  std::size_t total = 0;
  while (const std::size_t got = batch.next_rows(block.data(), 1000)) {
    for (std::size_t k = 0; k < got; ++k) {
      ASSERT_TRUE(single.next(row));
      ASSERT_EQ(block[2 * k], row[0]);
      ASSERT_EQ(block[2 * k + 1], row[1]);
    }
    total += got;
    EXPECT_EQ(batch.line_number(), single.line_number());
  }
  EXPECT_EQ(total, 10007U);
  EXPECT_FALSE(single.next(row));
}

TEST(FastReader, XzStageDeliversEveryBlockInOrder) {
  const std::size_t n = 600000;  // ~9 MB decompressed: more blocks than the stage's queue holds
  const auto p = scratch_file("big.csv.xz", xz_compress(counting_table(n)));
  io::TableReader r(p);
  std::vector<double> row;
  std::size_t rows = 0;
  while (r.next(row)) {
    ASSERT_EQ(row[0], static_cast<double>(rows));
    ASSERT_EQ(row[1], static_cast<double>(rows) * 0.25);
    ++rows;
  }
  EXPECT_EQ(rows, n);
}

TEST(FastReader, XzReaderClosedEarlyDoesNotHang) {
  const auto p = scratch_file("early.csv.xz", xz_compress(counting_table(600000)));
  for (int i = 0; i < 20; ++i) {
    io::TableReader r(p);  // the stage is blocked on a full queue when the reader goes away
    std::vector<double> row;
    ASSERT_TRUE(r.next(row));
  }
  io::LineReader never_read(p);  // destroyed before any block is taken
}

TEST(FastReader, CorruptXzIsAnInputError) {
  std::string z = xz_compress(counting_table(200000));
  const auto truncated = scratch_file("cut.csv.xz", z.substr(0, z.size() / 2));
  z[z.size() / 2] = static_cast<char>(z[z.size() / 2] ^ 0x55);
  const auto flipped = scratch_file("flip.csv.xz", z);
  const auto not_xz = scratch_file("plain.csv.xz", "a,b\n1,2\n");
  for (const auto& p : {truncated, flipped, not_xz}) {
    try {
      io::TableReader r(p);
      std::vector<double> row;
      while (r.next(row)) {
      }
      FAIL() << "expected InputError for " << p;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("xz"), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), p.string());
    }
  }
}
