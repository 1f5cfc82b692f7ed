#include "memsnav/io/parse.hpp"

#include <fast_float/fast_float.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string shown_excerpt(std::string_view tok, std::size_t max_chars) {
  // Input can be binary garbage: never echo raw bytes into a terminal or a log.
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  std::size_t i = 0;
  for (; i < tok.size() && i < max_chars; ++i) {
    const auto c = static_cast<unsigned char>(tok[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      s += static_cast<char>(c);
    } else {
      s += "\\x";
      s += kHex[c >> 4];
      s += kHex[c & 0xf];
    }
  }
  if (i < tok.size()) s += "...";
  return s;
}

namespace {
std::string shown(std::string_view tok) { return shown_excerpt(tok, 40); }

// fast_float returns +-inf / 0 where std::from_chars reports out of range; keep that distinction so a
// token like "1e400" is "out of range", not silently inf (rejected later as "not finite") or 0.
bool out_of_range(std::string_view tok, double v) {
  if (std::isinf(v)) {
    const char c = tok.front() == '-' ? (tok.size() > 1 ? tok[1] : '\0') : tok.front();
    return c == '.' || (c >= '0' && c <= '9');  // a numeral, not a spelling of "inf"
  }
  if (v != 0.0) return false;
  for (const char c : tok) {
    if (c == 'e' || c == 'E') break;
    if (c >= '1' && c <= '9') return true;  // nonzero mantissa underflowed to zero
  }
  return false;
}
}  // namespace

namespace {
// Eight ASCII digits at p (little-endian load), or false. Branch-free: a byte is a digit when its high
// nibble is 3 and adding 6 does not carry into the high nibble.
inline bool eight_digits(const char* p, std::uint64_t& value) {
  std::uint64_t v = 0;
  std::memcpy(&v, p, 8);
  if (((v & 0xF0F0F0F0F0F0F0F0ULL) | (((v + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) >> 4)) !=
      0x3333333333333333ULL)
    return false;
  v -= 0x3030303030303030ULL;                 // bytes 0..9, first digit in the lowest byte
  v = v * 10 + (v >> 8);                      // pairs: 10 d0 + d1 in bytes 0, 2, 4, 6
  v = (((v & 0x000000FF000000FFULL) * (100 + (1000000ULL << 32))) +
       (((v >> 16) & 0x000000FF000000FFULL) * (1 + (10000ULL << 32)))) >> 32;
  value = v & 0xFFFFFFFFULL;
  return true;
}

// Appends the digits at p (up to `last`) to mant; returns the end of the digits. Stops (returning
// nullptr) once more than 19 digits were taken: the mantissa might overflow.
inline const char* take_digits(const char* p, const char* last, std::uint64_t& mant, int& ndig) {
  std::uint64_t eight = 0;
  while (last - p >= 8 && ndig <= 11 && eight_digits(p, eight)) {
    mant = mant * 100000000ULL + eight;
    ndig += 8;
    p += 8;
  }
  while (p != last && static_cast<unsigned>(*p - '0') <= 9) {
    if (++ndig > 19) return nullptr;
    mant = mant * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  return p;
}

// Plain decimals ("-12.345", no exponent) of at most 19 digits whose mantissa is at most 2^53 with at
// most 22 fraction digits: mantissa and 10^k are exact doubles, so one IEEE division gives the
// correctly rounded value (Clinger's fast path), the same double fast_float returns. Anything else
// returns false with `first` unchanged, for fast_float.
inline bool parse_simple_decimal(const char*& first, const char* last, double& v) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* p = first;
  const bool neg = p != last && *p == '-';
  if (neg) ++p;
  std::uint64_t mant = 0;
  int ndig = 0;
  const char* q = take_digits(p, last, mant, ndig);
  if (!q) return false;
  const int int_digits = ndig;
  if (q != last && *q == '.') {
    q = take_digits(q + 1, last, mant, ndig);
    if (!q) return false;
  }
  if (ndig == 0 || (q != last && (*q == 'e' || *q == 'E'))) return false;
  const int frac = ndig - int_digits;
  if (mant > (std::uint64_t{1} << 53) || frac > 22) return false;
  const double m = static_cast<double>(mant);
  const double r = frac == 0 ? m : m / kPow10[frac];
  v = neg ? -r : r;
  first = q;
  return true;
}

// A finite, in-range number starting exactly at `first` (one optional '+'); advances `first`.
inline bool parse_number_fast(const char*& first, const char* last, double& v) {
  const char* p = first;
  if (p != last && *p == '+') ++p;  // accepted like parse_double does
  if (parse_simple_decimal(p, last, v)) {
    first = p;
    return true;
  }
  const auto res = fast_float::from_chars(p, last, v);
  if (res.ec != std::errc() || !std::isfinite(v)) return false;  // NaN/inf/garbage: the strict path decides
  if (v == 0.0 && out_of_range(std::string_view(p, static_cast<std::size_t>(res.ptr - p)), v)) return false;
  first = res.ptr;
  return true;
}
}  // namespace

bool parse_row_fast(std::string_view line, char delimiter, double* out, std::size_t n) {
  const char* p = line.data();
  const char* const end = p + line.size();
  const char d = delimiter;
  const auto pad = [d](char c) { return (c == ' ' || c == '\t' || c == '\r') && c != d; };
  if (n == 1) {  // one number per line: the most common long recording
    while (p != end && pad(*p)) ++p;
    if (!parse_number_fast(p, end, out[0])) return false;
    while (p != end && pad(*p)) ++p;
    return p == end;
  }
  for (std::size_t i = 0; i < n; ++i) {
    while (p != end && pad(*p)) ++p;
    if (!parse_number_fast(p, end, out[i])) return false;
    if (d == ' ') {
      if (p != end && !pad(*p)) return false;
      continue;
    }
    while (p != end && pad(*p)) ++p;
    if (i + 1 < n) {
      if (p == end || *p != d) return false;
      ++p;
    }
  }
  while (p != end && pad(*p)) ++p;
  return p == end;
}

double parse_double_allow_nonfinite(std::string_view tok, const std::string& file, std::size_t line,
                                    std::string_view field) {
  tok = trim(tok);
  if (tok.empty()) throw InputError(file, line, std::string(field), "empty field, expected a number");
  const char* first = tok.data();
  const char* last = tok.data() + tok.size();
  if (*first == '+') ++first;  // from_chars does not accept a leading '+'
  double v = 0.0;
  const auto [ptr, ec] = fast_float::from_chars(first, last, v);
  if (ec == std::errc() && out_of_range(std::string_view(first, static_cast<std::size_t>(ptr - first)), v))
    throw InputError(file, line, std::string(field), "number out of range: '" + shown(tok) + "'");
  if (ec != std::errc() || ptr != last)
    throw InputError(file, line, std::string(field), "not a number: '" + shown(tok) + "'");
  return v;
}

double parse_double(std::string_view tok, const std::string& file, std::size_t line, std::string_view field) {
  const double v = parse_double_allow_nonfinite(tok, file, line, field);
  if (!std::isfinite(v))
    throw InputError(file, line, std::string(field), "value is not finite: '" + shown(trim(tok)) + "'");
  return v;
}

long long parse_integer(std::string_view tok, const std::string& file, std::size_t line, std::string_view field) {
  tok = trim(tok);
  if (tok.empty()) throw InputError(file, line, std::string(field), "empty field, expected an integer");
  const char* first = tok.data();
  const char* last = tok.data() + tok.size();
  if (*first == '+') ++first;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc() && ptr == last) return v;
  const double d = parse_double(tok, file, line, field);
  if (d != std::floor(d) || std::fabs(d) > 9.0e15)
    throw InputError(file, line, std::string(field), "not an integer: '" + shown(tok) + "'");
  return static_cast<long long>(d);
}

void check_utf8(std::string_view text, const std::string& file) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b < 0x80) {
      line += b == '\n';
      ++i;
      continue;
    }
    // Length of the sequence and the range of its second byte (no overlong forms, surrogates or > U+10FFFF).
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (b >= 0xC2 && b <= 0xDF) {
      n = 2;
    } else if (b >= 0xE0 && b <= 0xEF) {
      n = 3;
      if (b == 0xE0) lo = 0xA0;
      if (b == 0xED) hi = 0x9F;
    } else if (b >= 0xF0 && b <= 0xF4) {
      n = 4;
      if (b == 0xF0) lo = 0x90;
      if (b == 0xF4) hi = 0x8F;
    }
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      ok = k == 1 ? (c >= lo && c <= hi) : (c >= 0x80 && c <= 0xBF);
    }
    if (!ok) throw InputError(file, line, "", "not valid UTF-8 text (byte " + shown_excerpt(text.substr(i, 1)) + ")");
    i += n;
  }
}

void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& out) {
  out.clear();
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return;
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = line.find(delimiter, start);
    if (pos == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return;
    }
    out.push_back(trim(line.substr(start, pos - start)));
    start = pos + 1;
  }
}

}  // namespace memsnav::io
