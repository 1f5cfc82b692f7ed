#include "memsnav/core/time_axis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "memsnav/core/error.hpp"
#include "memsnav/core/sample.hpp"

namespace memsnav {

namespace {

// Exact decimal seconds of a ns count ("0.165", "-2.5", "12"), for messages.
std::string seconds_text(std::int64_t t_ns) {
  const bool neg = t_ns < 0;
  const std::uint64_t a = neg ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1 : static_cast<std::uint64_t>(t_ns);
  char frac[16];
  std::snprintf(frac, sizeof frac, "%09llu", static_cast<unsigned long long>(a % 1000000000ULL));
  std::string f(frac);
  while (!f.empty() && f.back() == '0') f.pop_back();
  std::string s = (neg ? "-" : "") + std::to_string(a / 1000000000ULL);
  if (!f.empty()) s += "." + f;
  return s;
}

}  // namespace

std::optional<TimeColumn> find_time_column(const std::vector<std::string>& columns, std::string_view requested) {
  const auto index_of = [&](std::string_view name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return i;
    return std::nullopt;
  };
  if (!requested.empty()) {
    const auto i = index_of(requested);
    if (!i) return std::nullopt;
    double scale = 1e9;
    for (const auto& t : kTimeColumns)
      if (t.name == requested) scale = t.ns_per_unit;
    if (const auto u = unit_from_channel_name(requested); u && unit_info(*u).quantity == Quantity::time)
      scale = unit_info(*u).si_factor * 1e9;
    return TimeColumn{*i, std::string(requested), scale};
  }
  for (const auto& t : kTimeColumns)
    if (const auto i = index_of(t.name)) return TimeColumn{*i, std::string(t.name), t.ns_per_unit};
  return std::nullopt;
}

std::optional<TimeAxisOptions::Duplicates> duplicates_from_name(std::string_view name) {
  using D = TimeAxisOptions::Duplicates;
  for (const D d : {D::refuse, D::keep, D::nudge, D::rate})
    if (name == duplicates_name(d)) return d;
  return std::nullopt;
}

const char* duplicates_name(TimeAxisOptions::Duplicates policy) {
  switch (policy) {
    case TimeAxisOptions::Duplicates::refuse: return "refuse";
    case TimeAxisOptions::Duplicates::keep: return "keep";
    case TimeAxisOptions::Duplicates::nudge: return "nudge";
    case TimeAxisOptions::Duplicates::rate: return "rate";
  }
  return "refuse";
}

std::string duplicates_names() { return "refuse | keep | nudge | rate"; }

std::string time_column_names() {
  std::string s;
  for (const auto& t : kTimeColumns) s += (s.empty() ? "" : ", ") + std::string(t.name);
  return s;
}

TimeAxisCheck::TimeAxisCheck(std::string file, std::string field, TimeAxisOptions options)
    : file_(std::move(file)), field_(std::move(field)), opt_(options) {}

std::int64_t TimeAxisCheck::push_value(double value, double ns_per_unit, std::size_t line) {
  if (!std::isfinite(value)) throw InputError(file_, line, field_, "time is not a finite number");
  const double ns = value * ns_per_unit;
  if (!(std::fabs(ns) <= 9.2e18)) {
    char b[64];
    std::snprintf(b, sizeof b, "%.9g", value);
    throw InputError(file_, line, field_,
                     std::string("time ") + b + " is out of range (more than 292 years from 0; wrong unit?)");
  }
  auto t = static_cast<std::int64_t>(std::llround(ns));
  if (opt_.duplicates == TimeAxisOptions::Duplicates::nudge && n_ > 0 && t <= prev_ns_ && t >= prev_raw_ns_) {
    // Equal to the previous raw time (or between it and the nudged one): nudged past the last time.
    prev_raw_ns_ = t;
    ++duplicates_;
    t = prev_ns_ + std::max<std::int64_t>(opt_.nudge_ns, 1);
    push(t, line);
    return t;
  }
  prev_raw_ns_ = t;
  push(t, line);
  return t;
}

void TimeAxisCheck::push_slow(std::int64_t t_ns, std::size_t line) {
  if (n_ == 0) {
    first_ns_ = t_ns;
    if (opt_.nominal_dt_ns > 0) settle();
  } else {
    if (t_ns == prev_ns_) {
      if (opt_.duplicates == TimeAxisOptions::Duplicates::refuse)
        throw InputError(file_, line, field_,
                         "duplicate timestamp " + seconds_text(t_ns) + " s, same as line " + std::to_string(prev_line_) +
                             " (duplicated times are refused)");
      ++duplicates_;
      ++n_;
      return;  // keeps prev_line_: later messages name the first of the equal times
    }
    if (t_ns < prev_ns_)
      throw InputError(file_, line, field_,
                       "time goes backwards: " + seconds_text(t_ns) + " s after " + seconds_text(prev_ns_) + " s (line " +
                           std::to_string(prev_line_) + ")");
    const std::int64_t dt = t_ns - prev_ns_;
    if (!settled_) {
      probe_.push_back(Step{t_ns, dt, line, n_});
      if (probe_.size() >= std::max<std::size_t>(opt_.probe, 1)) settle();
    } else if (threshold_ns_ > 0 && dt > threshold_ns_) {
      gaps_.push_back(TimeGap{t_ns, dt, line, n_});
    }
  }
  ++n_;
  prev_ns_ = t_ns;
  prev_line_ = line;
}

void TimeAxisCheck::finish() {
  if (!settled_) settle();
}

void TimeAxisCheck::settle() {
  settled_ = true;
  double mean = 0.0;
  if (!probe_.empty()) {
    std::vector<std::int64_t> d;
    d.reserve(probe_.size());
    for (const auto& s : probe_) d.push_back(s.dt_ns);
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    median_ns_ = d[d.size() / 2];
    // Steps of more than 1000 median intervals are gaps under any rule; kept out of the mean so that
    // one absurd timestamp cannot make a regular clock look bursty and hide itself.
    const double cap = 1000.0 * static_cast<double>(median_ns_);
    std::size_t n = 0;
    for (const std::int64_t x : d)
      if (static_cast<double>(x) <= cap) {
        mean += static_cast<double>(x);
        ++n;
      }
    mean /= static_cast<double>(n);  // n >= 1: the median itself is below the cap
    probe_mean_ns_ = mean;
    bursty_ = static_cast<double>(median_ns_) < 0.5 * mean;
  }
  if (opt_.nominal_dt_ns > 0) median_ns_ = opt_.nominal_dt_ns;
  if (opt_.max_gap_ns > 0) {
    threshold_ns_ = opt_.max_gap_ns;
  } else if (opt_.nominal_dt_ns > 0) {
    threshold_ns_ = static_cast<std::int64_t>(opt_.gap_factor * static_cast<double>(opt_.nominal_dt_ns));
  } else if (!probe_.empty()) {
    threshold_ns_ = static_cast<std::int64_t>(bursty_ ? opt_.bursty_gap_factor * mean
                                                      : opt_.gap_factor * static_cast<double>(median_ns_));
  }
  if (threshold_ns_ > 0)
    for (const auto& s : probe_)
      if (s.dt_ns > threshold_ns_) gaps_.push_back(TimeGap{s.t_ns, s.dt_ns, s.line, s.index});
  probe_.clear();
  probe_.shrink_to_fit();
}

double TimeAxisCheck::mean_dt_s() const {
  if (n_ < 2) return 0.0;
  return static_cast<double>(prev_ns_ - first_ns_) * 1e-9 / static_cast<double>(n_ - 1);
}

}  // namespace memsnav
