#pragma once
// Streaming reader for numeric tables: CSV (',' ';' tab) or whitespace-separated text, optionally
// xz-compressed, with an optional header line and '#'-prefixed metadata lines ("# key: value") before
// it. Reads every format in ../shared/data that is text, and the project's CSV recordings.
// Every defect raises InputError with file, line and column name.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "memsnav/io/line_reader.hpp"

namespace memsnav::io {

struct TableOptions {
  /// 0 = detect from the first data/header line (',' then ';' then tab, else whitespace).
  char delimiter = 0;
  /// Header detection: nullopt = auto (the first non-comment line is a header when any field is not a
  /// number), true/false to force.
  std::optional<bool> header;
  /// Lines to skip at the very start (e.g. a truncated first line), before anything else.
  std::size_t skip_lines = 0;
  /// Accept NaN/inf values (returned as is) instead of raising an error.
  bool allow_nonfinite = false;
  /// Accept rows with fewer fields than the header (missing trailing fields become NaN).
  bool allow_short_rows = false;
};

class TableReader {
 public:
  explicit TableReader(const std::filesystem::path& path, TableOptions options = {});

  /// Column names: the header, or "c0", "c1", ... when there is none.
  const std::vector<std::string>& columns() const { return columns_; }
  /// "# key: value" lines seen before the header/first row, in order (key and value trimmed).
  const std::vector<std::pair<std::string, std::string>>& metadata() const { return metadata_; }
  /// Metadata value for key, if present.
  std::optional<std::string> meta(std::string_view key) const;
  /// Index of a column by exact name (case-sensitive), else nullopt.
  std::optional<std::size_t> column_index(std::string_view name) const;
  /// Index of a column by name, or throws InputError listing the available columns.
  std::size_t require_column(std::string_view name) const;
  bool has_header() const { return has_header_; }
  char delimiter() const { return delim_; }

  /// Next data row into `row` (resized to the number of columns); false at end of file.
  /// '#' lines and blank lines after the header are skipped.
  bool next(std::vector<double>& row);
  /// Up to max_rows next data rows, row-major into out[r * columns().size() + c]; returns the number
  /// of rows read (0 at end of file). Same rules and errors as next(); line_number() is that of the
  /// last row read. For bulk readers: no per-row vector.
  std::size_t next_rows(double* out, std::size_t max_rows);
  /// 1-based line number of the last row returned.
  std::size_t line_number() const { return reader_.line_number(); }
  const std::string& file() const { return reader_.name(); }

 private:
  bool read_row(double* out);
  void parse_row(std::string_view line, double* out);
  LineReader reader_;
  TableOptions opt_;
  char delim_ = ',';
  bool has_header_ = false;
  std::vector<std::string> columns_;
  std::vector<std::pair<std::string, std::string>> metadata_;
  std::vector<std::string_view> fields_;
  std::string pending_;  // first data line when there is no header
  bool has_pending_ = false;
  std::size_t pending_line_ = 0;
  std::size_t first_data_line_ = 0;  // line of the first data row when there is no header (0 = header)
};

}  // namespace memsnav::io
