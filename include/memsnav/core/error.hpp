#pragma once
// The error policy. Core code never prints or exits:
//  * bad external input -> InputError (file, line, field, message), caught and printed by the CLI;
//  * broken preconditions of a pure function -> std::invalid_argument / std::domain_error;
//  * expected outcomes (saturation, not stationary) -> flags in return values.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace memsnav {

/// A defect in input data or configuration: names where it is so the user can fix it.
class InputError : public std::runtime_error {
 public:
  /// file: path (or "<stdin>", "<config>"); line: 1-based, 0 when not applicable; field: column or key
  /// name, empty when not applicable.
  InputError(std::string file, std::size_t line, std::string field, const std::string& message)
      : std::runtime_error(format(file, line, field, message)),
        file_(std::move(file)),
        line_(line),
        field_(std::move(field)),
        message_(message) {}

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  const std::string& field() const noexcept { return field_; }
  const std::string& message() const noexcept { return message_; }

 private:
  static std::string format(const std::string& file, std::size_t line, const std::string& field,
                            const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!field.empty()) s += ": field '" + field + "'";
    s += ": " + message;
    return s;
  }
  std::string file_;
  std::size_t line_;
  std::string field_;
  std::string message_;
};

}  // namespace memsnav
