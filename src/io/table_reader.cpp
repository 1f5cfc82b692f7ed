#include "memsnav/io/table_reader.hpp"

#include <charconv>
#include <cmath>

#include "memsnav/core/error.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace {
char detect_delimiter(std::string_view line) {
  for (char c : {',', ';', '\t'})
    if (line.find(c) != std::string_view::npos) return c;
  return ' ';
}
bool is_number(std::string_view tok) {
  tok = trim(tok);
  if (tok.empty()) return false;
  const char* first = tok.data();
  if (*first == '+') ++first;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(first, tok.data() + tok.size(), v);
  return ec == std::errc() && ptr == tok.data() + tok.size();
}
}  // namespace

TableReader::TableReader(const std::filesystem::path& path, TableOptions options)
    : reader_(path), opt_(options) {
  std::string_view line;
  for (std::size_t i = 0; i < opt_.skip_lines; ++i)
    if (!reader_.next(line)) break;
  while (reader_.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (t.front() == '#') {
      std::string_view body = trim(t.substr(1));
      const auto colon = body.find(':');
      if (colon != std::string_view::npos)
        metadata_.emplace_back(std::string(trim(body.substr(0, colon))), std::string(trim(body.substr(colon + 1))));
      else if (!body.empty())
        metadata_.emplace_back(std::string(body), std::string());
      continue;
    }
    delim_ = opt_.delimiter ? opt_.delimiter : detect_delimiter(t);
    split_fields(t, delim_, fields_);
    bool header = false;
    if (opt_.header) {
      header = *opt_.header;
    } else {
      for (auto f : fields_)
        if (!is_number(f) && f != "nan" && f != "NaN") header = true;
    }
    if (header) {
      has_header_ = true;
      for (auto f : fields_) {
        std::string name(trim(f));
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        columns_.push_back(name);
      }
    } else {
      for (std::size_t i = 0; i < fields_.size(); ++i) columns_.push_back("c" + std::to_string(i));
      pending_ = std::string(t);
      has_pending_ = true;
      pending_line_ = reader_.line_number();
      first_data_line_ = pending_line_;
    }
    return;
  }
  throw InputError(reader_.name(), 0, "", "empty file: no header and no data rows");
}

std::optional<std::string> TableReader::meta(std::string_view key) const {
  for (const auto& [k, v] : metadata_)
    if (k == key) return v;
  return std::nullopt;
}

std::optional<std::size_t> TableReader::column_index(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  return std::nullopt;
}

std::size_t TableReader::require_column(std::string_view name) const {
  if (auto i = column_index(name)) return *i;
  std::string avail;
  for (const auto& c : columns_) avail += (avail.empty() ? "" : ", ") + shown_excerpt(c);
  throw InputError(reader_.name(), 0, shown_excerpt(name), "no such column; available: " + avail);
}

void TableReader::parse_row(std::string_view line, double* out) {
  split_fields(line, delim_, fields_);
  const std::size_t n = columns_.size();
  const std::size_t line_no = has_pending_ ? pending_line_ : reader_.line_number();
  if (fields_.size() > n || (fields_.size() < n && !opt_.allow_short_rows)) {
    std::string why = "expected " + std::to_string(n) + " fields, found " + std::to_string(fields_.size());
    // Widths taken from a header-less first row that has fewer fields than the rest: a logger's first
    // line cut short when it started writing mid-record.
    if (!has_header_ && fields_.size() > n && first_data_line_ > 0 && line_no > first_data_line_)
      why += " (the widths come from the first data row, line " + std::to_string(first_data_line_) + ", with " +
             std::to_string(n) + ": a truncated first line? skip leading rows to read the rest)";
    throw InputError(reader_.name(), line_no, "", why);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (i >= fields_.size()) {
      out[i] = std::nan("");
      continue;
    }
    out[i] = opt_.allow_nonfinite ? parse_double_allow_nonfinite(fields_[i], reader_.name(), line_no, columns_[i])
                                  : parse_double(fields_[i], reader_.name(), line_no, columns_[i]);
  }
}

// One data row into out[0..n); false at end of file. A line of numbers is neither blank nor a comment:
// it is tried first, and only a line the one-pass parser declines is trimmed and classified.
inline bool TableReader::read_row(double* out) {
  const std::size_t n = columns_.size();
  if (has_pending_) {
    if (!parse_row_fast(pending_, delim_, out, n)) parse_row(pending_, out);
    has_pending_ = false;
    return true;
  }
  std::string_view line;
  while (reader_.next(line)) {
    if (parse_row_fast(line, delim_, out, n)) return true;
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    parse_row(line, out);
    return true;
  }
  return false;
}

bool TableReader::next(std::vector<double>& row) {
  if (row.size() != columns_.size()) row.resize(columns_.size());
  return read_row(row.data());
}

std::size_t TableReader::next_rows(double* out, std::size_t max_rows) {
  const std::size_t n = columns_.size();
  std::size_t rows = 0;
  while (rows < max_rows && read_row(out + rows * n)) ++rows;
  return rows;
}

}  // namespace memsnav::io
