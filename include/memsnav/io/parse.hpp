#pragma once
// Strict number parsing for every reader: the whole token must be a finite number, or an InputError
// names the file, line and field. Fast (fast_float, correctly rounded), no locale.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav::io {

/// Parse a finite double from the whole of `tok` (surrounding spaces allowed). Throws InputError
/// (file, line, field) for empty/garbage/NaN/inf/out-of-range tokens.
double parse_double(std::string_view tok, const std::string& file, std::size_t line, std::string_view field);
/// As parse_double but NaN/inf are returned instead of rejected (for callers that check themselves).
double parse_double_allow_nonfinite(std::string_view tok, const std::string& file, std::size_t line,
                                    std::string_view field);
/// Parse an integer from the whole of `tok`; a decimal like "512.0" with zero fraction is accepted.
long long parse_integer(std::string_view tok, const std::string& file, std::size_t line, std::string_view field);

/// The hot path of table readers: parses a line of exactly `n` fields split by `delimiter` (the rules of
/// split_fields), each a finite number parse_double accepts, into out[0..n). Returns false, with out
/// partly written, for anything else (blank or comment line, other field count, NaN, garbage); the
/// caller then takes the strict field-by-field path, which decides and names the error. Values are
/// identical to parse_double's.
bool parse_row_fast(std::string_view line, char delimiter, double* out, std::size_t n);

/// `tok` made safe for an error message: non-printable bytes and '\' as \xNN, cut after max_chars
/// input bytes with "..." appended.
std::string shown_excerpt(std::string_view tok, std::size_t max_chars = 40);

/// Throws InputError (file, line of the first bad byte) unless `text` is valid UTF-8: YAML files must be,
/// and their text ends up in JSON output, which cannot hold other bytes.
void check_utf8(std::string_view text, const std::string& file);

/// Split a line into fields. delimiter ',' / ';' / '\t' splits on that character (fields trimmed);
/// delimiter ' ' splits on runs of whitespace. Views point into `line`.
void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& out);

/// Trim spaces and tabs.
std::string_view trim(std::string_view s);

}  // namespace memsnav::io
