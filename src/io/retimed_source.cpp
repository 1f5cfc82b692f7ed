#include "memsnav/io/retimed_source.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/paced_source.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

namespace {

std::string retime_field(const Source& s) {
  const TimeAxisCheck* a = s.time_axis();
  return a && !a->field().empty() ? a->field() : std::string("t_s");
}

std::string retime_file(const Source& s, const std::string& fallback) {
  const std::string f = s.position().file;
  return f.empty() ? fallback : f;
}

// Mean interval within the segments between steps longer than `split_ns` (0: no split), ns; 0 when no
// segment has two samples.
double segment_mean_interval_ns(const std::vector<std::int64_t>& t, double split_ns) {
  double span = 0.0, intervals = 0.0;
  std::size_t begin = 0;
  for (std::size_t i = 1; i <= t.size(); ++i) {
    if (i == t.size() || (split_ns > 0.0 && static_cast<double>(t[i] - t[i - 1]) > split_ns)) {
      if (i - begin >= 2) {
        span += static_cast<double>(t[i - 1] - t[begin]);
        intervals += static_cast<double>(i - 1 - begin);
      }
      begin = i;
    }
  }
  return intervals > 0.0 ? span / intervals : 0.0;
}

}  // namespace

double estimate_rate_hz(Source& src) {
  std::vector<std::int64_t> t;
  Frame f;
  while (src.next(f)) t.push_back(f.t_ns);
  const std::string file = retime_file(src, src.info().device);
  const std::string field = retime_field(src);
  if (t.size() < 3)
    throw InputError(file, 0, field,
                     std::to_string(t.size()) + " sample(s): too few to estimate the sample rate (time policy rate)");
  // A gap lengthens the whole-record mean; splitting at gaps of the current estimate and averaging
  // within the pieces converges in a few rounds (the estimate only shrinks).
  double p = segment_mean_interval_ns(t, 0.0);
  for (int round = 0; round < 8 && p > 0.0; ++round) {
    const double q = segment_mean_interval_ns(t, (kRetimeJitterPeriods + 1.0) * p);
    if (!(q > 0.0) || q == p) break;
    p = q;
  }
  if (!(p > 0.0))
    throw InputError(file, 0, field, "the timestamps never advance: no sample rate to estimate (time policy rate)");
  return 1e9 / p;
}

RetimedSource::RetimedSource(std::unique_ptr<Source> inner, RetimeOptions options)
    : inner_(std::move(inner)), opt_(options), axis_(std::string(), std::string()) {
  if (!inner_) throw std::invalid_argument("RetimedSource: no source");
  if (!(opt_.rate_hz > 0.0 && opt_.rate_hz <= 1e9))
    throw std::invalid_argument("RetimedSource: rate must be in (0, 1e9] Hz");
  period_ns_ = 1e9 / opt_.rate_hz;
  const double check_gap_ns = opt_.time.max_gap_ns > 0 ? static_cast<double>(opt_.time.max_gap_ns)
                                                       : opt_.time.gap_factor * period_ns_;
  gap_ns_ = std::max((kRetimeJitterPeriods + 1.0) * period_ns_, check_gap_ns);
  field_ = retime_field(*inner_);
  info_ = inner_->info();
  retime_ = RetimeInfo{opt_.rate_hz, opt_.rate_given, opt_.rate_of_source, 0, 0.0, 1};
  const std::string from = info_.time_source.empty() ? std::string("the source's clock") : info_.time_source;
  // "column ..." first: the readers that split at gaps and take the interval from time_axis() treat
  // the rebuilt times as they treat a time column.
  info_.time_source = (from.rfind("column ", 0) == 0 ? from : "column " + field_) + ", times rebuilt at " +
                      fmt::format("{:.6g}", opt_.rate_hz) + " Hz (time policy rate, " +
                      (opt_.rate_of_source ? "the source's nominal rate"
                       : opt_.rate_given ? "rate given"
                                         : "rate estimated from the timestamps") + ")";
  TimeAxisOptions out;
  out.nominal_dt_ns = std::max<std::int64_t>(1, std::llround(period_ns_));
  // Inside a grid the steps are the period (to 1 ns); a step over two periods is an anchoring gap.
  out.max_gap_ns = std::max<std::int64_t>(2, std::llround(2.0 * period_ns_));
  axis_ = TimeAxisCheck(retime_file(*inner_, info_.device), field_, out);
}

void RetimedSource::fail(const std::string& message) const {
  throw InputError(retime_file(*inner_, info_.device), inner_->position_line(), field_, message);
}

void RetimedSource::retime(Frame& f) {
  const std::int64_t logger = f.t_ns;
  const std::size_t line = inner_->position_line();
  RetimeInfo& r = retime_;
  std::int64_t t = logger;
  if (n_ == 0) {
    anchor_ns_ = logger;
    anchor_index_ = 0;
  } else {
    if (logger < prev_logger_ns_)
      fail(fmt::format("time goes backwards: {:.9g} s after {:.9g} s (line {})", static_cast<double>(logger) * 1e-9,
                       static_cast<double>(prev_logger_ns_) * 1e-9, prev_line_));
    if (logger == prev_logger_ns_) ++r.logger_duplicates;
    const double step = static_cast<double>(logger - prev_logger_ns_);
    if (step > gap_ns_ && static_cast<double>(logger - prev_out_ns_) > 2.0 * period_ns_) {
      if (!opt_.split_gaps)
        fail(fmt::format("time gap of {:.6g} s after line {} ({:.1f} periods at {:.6g} Hz; more than {:.6g} s is a "
                         "gap): times rebuilt from the rate cannot span it (time policy rate; a command that "
                         "splits at gaps, such as allan or psd, anchors the times anew there)",
                         step * 1e-9, prev_line_, step / period_ns_, opt_.rate_hz, gap_ns_ * 1e-9));
      anchor_ns_ = logger;
      anchor_index_ = n_;
      ++r.segments;
    } else {
      t = anchor_ns_ + std::llround(static_cast<double>(n_ - anchor_index_) * period_ns_);
      const double off = static_cast<double>(logger - t);
      const double tol = kRetimeJitterPeriods * period_ns_ + kRetimeRateTolerance * static_cast<double>(t - anchor_ns_);
      if (std::fabs(off) > tol)
        fail(fmt::format("the logger's time {:.9g} s is {:.4g} s {} the time rebuilt at {:.6g} Hz ({:.9g} s; "
                         "tolerance {:.4g} s = {:g} periods + {:g} % of the {:.6g} s since the anchor at {:.9g} s): "
                         "the timestamps disagree with the {} rate (time policy rate)",
                         static_cast<double>(logger) * 1e-9, std::fabs(off) * 1e-9, off > 0 ? "after" : "before",
                         opt_.rate_hz, static_cast<double>(t) * 1e-9, tol * 1e-9, kRetimeJitterPeriods,
                         100.0 * kRetimeRateTolerance, static_cast<double>(t - anchor_ns_) * 1e-9,
                         static_cast<double>(anchor_ns_) * 1e-9, opt_.rate_given ? "given" : "estimated"));
      r.max_offset_s = std::max(r.max_offset_s, std::fabs(off) * 1e-9);
    }
  }
  axis_.push(t, line);
  f.t_ns = t;
  prev_logger_ns_ = logger;
  prev_out_ns_ = t;
  prev_line_ = line;
  ++n_;
}

bool RetimedSource::next(Frame& out) {
  if (!inner_->next(out)) {
    axis_.finish();
    return false;
  }
  retime(out);
  return true;
}

PollStatus RetimedSource::poll(Frame& out, std::chrono::nanoseconds timeout) {
  const PollStatus s = inner_->poll(out, timeout);
  if (s == PollStatus::frame) retime(out);
  if (s == PollStatus::end) axis_.finish();
  return s;
}

SourceStats RetimedSource::stats() const {
  SourceStats s = inner_->stats();
  s.time_gaps = axis_.gaps().size();
  s.duplicate_times = retime_.logger_duplicates;
  return s;
}

std::unique_ptr<Source> open_retimed(const std::function<std::unique_ptr<Source>()>& open, bool file,
                                     const std::string& spec, const SourceOptions& options) {
  RetimeOptions ro;
  ro.split_gaps = options.splits_time_gaps;
  ro.time = options.time;
  if (options.table_rate_hz) {
    ro.rate_hz = *options.table_rate_hz;
    ro.rate_given = true;
    if (!(ro.rate_hz > 0.0 && ro.rate_hz <= 1e9))
      throw InputError(spec, 0, "rate_hz", fmt::format("sample rate {:g} Hz is not in (0, 1e9] Hz", ro.rate_hz));
    return std::make_unique<RetimedSource>(open(), ro);
  }
  if (file) {
    auto probe = open();
    ro.rate_hz = estimate_rate_hz(*probe);
    if (!(ro.rate_hz <= 1e9))
      throw InputError(retime_file(*probe, spec), 0, retime_field(*probe),
                       fmt::format("estimated sample rate {:g} Hz is above 1e9 Hz (time policy rate)", ro.rate_hz));
    probe.reset();
    return std::make_unique<RetimedSource>(open(), ro);
  }
  auto src = open();
  if (!(src->info().rate_hz > 0.0 && src->info().rate_hz <= 1e9))
    throw InputError(spec, 0, "rate_hz",
                     "the time policy rate on a stream needs the sample rate given: a stream's rate cannot be "
                     "estimated from timestamps not yet read, and this source reports none");
  ro.rate_hz = src->info().rate_hz;
  ro.rate_given = true;  // the device's own nominal rate
  ro.rate_of_source = true;
  return std::make_unique<RetimedSource>(std::move(src), ro);
}

const RetimeInfo* retime_info(const Source& src) {
  if (const auto* r = dynamic_cast<const RetimedSource*>(&src)) return &r->retime();
  if (const auto* p = dynamic_cast<const PacedSource*>(&src)) return retime_info(p->inner());
  return nullptr;
}

std::string retime_note(const RetimeInfo& r) {
  std::string s = fmt::format("times rebuilt at {:.6g} Hz from the {} (time policy rate): {} repeated logger time(s), "
                              "the logger's times within {:.3g} s of the rebuilt ones",
                              r.rate_hz,
                              r.rate_of_source ? "source's nominal rate"
                              : r.rate_given   ? "rate given"
                                               : "logger's mean rate",
                              r.logger_duplicates,
                              r.max_offset_s);
  if (r.segments > 1) s += fmt::format(", {} grids (anchored anew after each time gap)", r.segments);
  return s;
}

}  // namespace memsnav::io
