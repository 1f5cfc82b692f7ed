#include "memsnav/io/parse.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

namespace {
std::string shown(std::string_view tok) {
  std::string s(tok.substr(0, 40));
  if (tok.size() > 40) s += "...";
  return s;
}
}  // namespace

double parse_double_allow_nonfinite(std::string_view tok, const std::string& file, std::size_t line,
                                    std::string_view field) {
  tok = trim(tok);
  if (tok.empty()) throw InputError(file, line, std::string(field), "empty field, expected a number");
  const char* first = tok.data();
  const char* last = tok.data() + tok.size();
  if (*first == '+') ++first;  // from_chars does not accept a leading '+'
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range)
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
