#include "memsnav/core/iio_scan.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

namespace memsnav {

namespace {

// Digits at the front of `s` -> value; advances s. Throws when none.
unsigned take_uint(std::string_view& s, std::string_view text, const char* what) {
  unsigned v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr == s.data())
    throw std::invalid_argument("IIO scan type '" + std::string(text) + "': expected " + what);
  s.remove_prefix(static_cast<std::size_t>(r.ptr - s.data()));
  return v;
}

void expect(std::string_view& s, std::string_view token, std::string_view text) {
  if (s.substr(0, token.size()) != token)
    throw std::invalid_argument("IIO scan type '" + std::string(text) + "': expected '" + std::string(token) +
                                "' (format [be|le]:[s|u]BITS/STORAGE>>SHIFT)");
  s.remove_prefix(token.size());
}

}  // namespace

IioScanType parse_iio_scan_type(std::string_view text) {
  std::string_view s = text;
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  const std::string_view all = s;
  IioScanType t;
  if (s.substr(0, 3) == "be:") t.big_endian = true;
  else if (s.substr(0, 3) != "le:") expect(s, "le:", all);
  s.remove_prefix(3);
  if (s.empty() || (s.front() != 's' && s.front() != 'u')) expect(s, "s", all);
  t.is_signed = s.front() == 's';
  s.remove_prefix(1);
  t.bits = take_uint(s, all, "the number of bits");
  expect(s, "/", all);
  t.storage_bits = take_uint(s, all, "the storage bits");
  if (!s.empty() && s.front() == 'X') {
    s.remove_prefix(1);
    t.repeat = take_uint(s, all, "the repeat count");
  }
  expect(s, ">>", all);
  t.shift = take_uint(s, all, "the shift");
  if (!s.empty()) throw std::invalid_argument("IIO scan type '" + std::string(all) + "': trailing characters");
  const unsigned st = t.storage_bits;
  if (st != 8 && st != 16 && st != 32 && st != 64)
    throw std::invalid_argument("IIO scan type '" + std::string(all) + "': storage must be 8, 16, 32 or 64 bits");
  if (t.bits == 0 || t.bits + t.shift > st)
    throw std::invalid_argument("IIO scan type '" + std::string(all) + "': bits + shift exceed the storage");
  if (t.repeat == 0 || t.repeat > 1024)
    throw std::invalid_argument("IIO scan type '" + std::string(all) + "': repeat must be 1..1024");
  return t;
}

std::string iio_scan_type_text(const IioScanType& t) {
  std::string s = t.big_endian ? "be:" : "le:";
  s += t.is_signed ? 's' : 'u';
  s += std::to_string(t.bits) + "/" + std::to_string(t.storage_bits);
  if (t.repeat > 1) s += "X" + std::to_string(t.repeat);
  return s + ">>" + std::to_string(t.shift);
}

std::vector<std::size_t> iio_scan_offsets(std::span<const IioScanType> in_index_order, std::size_t& scan_bytes) {
  std::vector<std::size_t> off;
  off.reserve(in_index_order.size());
  std::size_t at = 0, largest = 1;
  for (const auto& t : in_index_order) {
    // The kernel aligns each channel to its storage size (iio_compute_scan_bytes), repeats included.
    const std::size_t align = std::max<std::size_t>(t.bytes(), 1);
    at = (at + align - 1) / align * align;
    off.push_back(at);
    at += t.bytes();
    largest = std::max(largest, align);
  }
  scan_bytes = (at + largest - 1) / largest * largest;
  return off;
}

std::int64_t iio_scan_decode(const IioScanType& t, const std::uint8_t* storage) {
  const unsigned n = t.storage_bits / 8;
  std::uint64_t v = 0;
  for (unsigned i = 0; i < n; ++i) {
    const std::uint64_t byte = storage[t.big_endian ? i : n - 1 - i];
    v = (v << 8) | byte;
  }
  v >>= t.shift;
  if (t.bits < 64) {
    const std::uint64_t mask = (std::uint64_t{1} << t.bits) - 1;
    v &= mask;
    if (t.is_signed && (v >> (t.bits - 1)) & 1U) v |= ~mask;  // sign extension
  }
  return static_cast<std::int64_t>(v);
}

std::int64_t iio_scan_min(const IioScanType& t) {
  if (!t.is_signed) return 0;
  return t.bits >= 64 ? INT64_MIN : -(std::int64_t{1} << (t.bits - 1));
}

std::int64_t iio_scan_max(const IioScanType& t) {
  if (t.bits >= 64) return INT64_MAX;
  if (t.is_signed) return (std::int64_t{1} << (t.bits - 1)) - 1;
  return t.bits >= 63 ? INT64_MAX : (std::int64_t{1} << t.bits) - 1;
}

}  // namespace memsnav
