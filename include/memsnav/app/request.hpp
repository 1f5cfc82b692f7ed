#pragma once
// The application layer: one function per job (run_session, process, allan, psd, spec_check, calib_*,
// navigate, ...), a typed request in, a typed result out. No printing, no clocks of its own, and no
// command-line option names: a bad request field raises RequestError naming the *request field*
// ("rate_hz", "plus_g[1]"), and the CLI rewrites it into its option spelling ("--rate", "--plus-g").
// Bad data in files stays an InputError (file, line, field), exactly as io raises it.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

namespace memsnav::app {

/// A request that cannot be carried out as given (value out of range, missing input, contradictory
/// fields). field(): the request member's name, optionally with an index ("plus_g[1]").
class RequestError : public std::invalid_argument {
 public:
  RequestError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)), message_(message) {}
  const std::string& field() const noexcept { return field_; }
  const std::string& message() const noexcept { return message_; }

 private:
  std::string field_;
  std::string message_;
};

/// Progress of a long job: a short human line ("read 3 of 12 files") or rows so far. Jobs call it from
/// the calling thread; an empty function means no progress reports.
using ProgressFn = std::function<void(const std::string& what, std::uint64_t done, std::uint64_t total)>;

}  // namespace memsnav::app
