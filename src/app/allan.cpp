// The `allan` job: request checks, clock and gap policy, tau grid, memory budget, streaming the file
// through allan::StreamingAllan, and the per-channel fits. Formats and writers are in io/allan_io.
#include "memsnav/app/allan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fmt/format.h>
#include <mutex>
#include <thread>

#include "clock.hpp"
#include "memsnav/core/cores.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/channels.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::app {

using allan::Kind;
using allan::StreamingAllan;
using allan::TauPoint;
using io::AllanRun;

namespace {

void check_request(const AllanRequest& q) {
  if (q.file.empty()) throw RequestError("file", "no input file");
  if (q.rate_hz && (!(*q.rate_hz > 0.0) || !std::isfinite(*q.rate_hz)))
    throw RequestError("rate_hz", "must be a positive number (Hz)");
  if (q.taus == TauGrid::per_decade && (q.per_decade < 1 || q.per_decade > 1000))
    throw RequestError("per_decade", fmt::format("must be 1..1000 averaging times per decade, got {}", q.per_decade));
  if (q.taus == TauGrid::list) {
    if (q.taus_s.empty()) throw RequestError("taus_s", "no averaging time given");
    for (double t : q.taus_s)
      if (!(t > 0.0) || !std::isfinite(t))
        throw RequestError("taus_s", fmt::format("{:g} is not a positive number of seconds", t));
  }
  if (q.max_gap_s && (!(*q.max_gap_s > 0.0) || !std::isfinite(*q.max_gap_s)))
    throw RequestError("max_gap_s", fmt::format("must be a positive number of seconds, got {:g}", *q.max_gap_s));
  if (!(q.gap_factor > 1.0) || !std::isfinite(q.gap_factor))
    throw RequestError("gap_factor", "must be a number > 1");
  if (!(q.confidence > 0.0 && q.confidence < 1.0)) throw RequestError("confidence", "must be in (0, 1)");
  if (!q.unit.empty() && !io::allan_unit("", q.unit))
    throw RequestError("unit", "unknown unit '" + q.unit + "' (dps, radps, g, mg, mps2, counts, V, mV)");
}

// The estimators take the rows in pushes of at most kPush rows, cut at every kPush-th row of the file
// and at every time gap. The cuts fix the grouping of the estimator's sums (each push is one batch),
// hence the last bits of every deviation: they are those of the 65 536-row blocks this command has
// always pushed, whatever the size of the reads below. Large pushes also let the estimator split its
// levels across threads.
constexpr std::size_t kPush = 65536;
// Rows per read from the stream. A read block holds a row's time, line, saturation flags and values
// (28 bytes for one channel); a unit (below) only what the estimators and the clock need (8 bytes), so
// small reads keep the pipe's memory at about that of its units.
constexpr std::size_t kReadRows = 4096;

// Up to kPush consecutive rows as the estimators take them: values per channel, the time gaps before
// rows of the unit, each gap-free piece's first and last time, and the clipped samples per channel.
struct PushUnit {
  std::size_t rows = 0;
  std::vector<std::vector<double>> values;  // values[c][row]
  std::vector<std::size_t> gap_before;      // rows of this unit preceded by a time gap (increasing)
  std::vector<TimeGap> gaps;                // the gap before each gap_before row
  // piece p: rows [gap_before[p-1], gap_before[p]) (0 and rows at the ends); times of non-empty pieces, ns
  std::vector<std::int64_t> t_first, t_last;
  std::vector<std::uint64_t> clipped;       // samples flagged clipped, per channel
  std::size_t piece_begin(std::size_t p) const { return p == 0 ? 0 : gap_before[p - 1]; }
  std::size_t piece_end(std::size_t p) const { return p < gap_before.size() ? gap_before[p] : rows; }
};

// Reads the stream in kReadRows blocks and cuts it into units aligned to the kPush-th rows of the file.
// The first block is read by the caller (the clock is judged on the stream's probe before any row).
class PushReader {
 public:
  PushReader(io::ChannelStream& stream, io::ChannelColumns first, std::size_t channels)
      : stream_(stream), axis_(stream.source().time_axis()), block_(std::move(first)), channels_(channels) {}

  /// Fills u with the next unit; false (u empty) at the end of the stream.
  bool fill(PushUnit& u) {
    u.rows = 0;
    u.values.resize(channels_);
    for (auto& v : u.values) {
      v.clear();
      v.reserve(kPush);
    }
    u.gap_before.clear();
    u.gaps.clear();
    u.t_first.assign(1, 0);
    u.t_last.assign(1, 0);
    u.clipped.assign(channels_, 0);
    while (u.rows < kPush) {
      if (pos_ == block_.rows()) {
        if (ended_) break;
        pos_ = 0;
        next_gap_in_block_ = 0;
        if (!stream_.next_block(block_, kReadRows)) {  // leaves the block empty
          ended_ = true;
          break;
        }
      }
      take(u, std::min(block_.rows() - pos_, kPush - u.rows));
    }
    return u.rows > 0;
  }

 private:
  // Rows [pos_, pos_ + n) of the read block join the unit.
  void take(PushUnit& u, std::size_t n) {
    const std::size_t b = pos_, e = pos_ + n;
    for (std::size_t c = 0; c < channels_; ++c)
      u.values[c].insert(u.values[c].end(), block_.values[c].begin() + static_cast<std::ptrdiff_t>(b),
                         block_.values[c].begin() + static_cast<std::ptrdiff_t>(e));
    for (std::size_t r = b; r < e; ++r)
      if (const std::uint32_t sat = block_.saturated[r]; sat != 0)
        for (std::size_t c = 0; c < channels_; ++c) u.clipped[c] += (sat >> c) & 1U;
    std::size_t r = b;  // start of the current piece in the block
    const auto close_piece = [&](std::size_t end) {
      if (end <= r) return;
      const std::size_t p = u.gap_before.size();
      if (u.piece_begin(p) == u.rows + (r - b)) u.t_first[p] = block_.t_ns[r];  // the piece starts here
      u.t_last[p] = block_.t_ns[end - 1];
    };
    while (next_gap_in_block_ < block_.gap_before.size() && block_.gap_before[next_gap_in_block_] < e) {
      const std::size_t g = block_.gap_before[next_gap_in_block_++];
      close_piece(g);
      u.gap_before.push_back(u.rows + (g - b));
      u.gaps.push_back(axis_->gaps()[gaps_seen_++]);
      u.t_first.push_back(0);
      u.t_last.push_back(0);
      r = g;
    }
    close_piece(e);
    u.rows += n;
    pos_ = e;
  }

  io::ChannelStream& stream_;
  const TimeAxisCheck* axis_;
  io::ChannelColumns block_;
  std::size_t channels_;
  std::size_t pos_ = 0, next_gap_in_block_ = 0, gaps_seen_ = 0;
  bool ended_ = false;
};

// Fills units on a thread of its own, one unit ahead of the caller, so that reading (parsing the text,
// the source's checks) overlaps with the estimator on a second core. Units come out in the order read;
// an error of the reader is rethrown by next() where the unit it stopped in would have come, so errors
// are those of a single-threaded read. The caller must not look at the stream while the pipe runs.
class PushPipe {
 public:
  explicit PushPipe(PushReader& reader) : reader_(reader) { thread_ = std::thread([this] { produce(); }); }
  ~PushPipe() {
    {
      std::lock_guard<std::mutex> g(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  PushPipe(const PushPipe&) = delete;
  PushPipe& operator=(const PushPipe&) = delete;

  /// The next unit (valid until the next call), or nullptr at the end of the stream.
  const PushUnit* next() {
    std::unique_lock<std::mutex> lk(mu_);
    if (holding_) {  // the caller is done with the previous unit: its slot is free again
      ++consumed_;
      holding_ = false;
      cv_.notify_all();
    }
    cv_.wait(lk, [&] { return produced_ > consumed_ || ended_; });
    if (produced_ > consumed_) {
      holding_ = true;
      return &slots_[consumed_ % kSlots];
    }
    if (failure_) std::rethrow_exception(failure_);
    return nullptr;
  }

 private:
  static constexpr std::size_t kSlots = 2;  // one being filled, one being estimated
  void produce() {
    try {
      for (;;) {
        std::uint64_t slot = 0;
        {
          std::unique_lock<std::mutex> lk(mu_);
          cv_.wait(lk, [&] { return produced_ - consumed_ < kSlots || stop_; });
          if (stop_) return;
          slot = produced_;
        }
        const bool more = reader_.fill(slots_[slot % kSlots]);
        std::lock_guard<std::mutex> g(mu_);
        if (!more) {
          ended_ = true;
          cv_.notify_all();
          return;
        }
        ++produced_;
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> g(mu_);
      failure_ = std::current_exception();
      ended_ = true;
      cv_.notify_all();
    }
  }
  PushReader& reader_;
  std::array<PushUnit, kSlots> slots_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::uint64_t produced_ = 0, consumed_ = 0;  // units filled / released by the caller
  bool holding_ = false, ended_ = false, stop_ = false;
  std::exception_ptr failure_;
  std::thread thread_;
};

// Hands every unit of the stream to consume(unit): read on a thread of their own when `pipe`, else in
// turn.
template <class Consume>
void feed_units(PushReader& reader, bool pipe, Consume&& consume) {
  if (pipe) {
    PushPipe units(reader);
    for (const PushUnit* u = units.next(); u; u = units.next()) consume(*u);
  } else {
    PushUnit u;
    while (reader.fill(u)) consume(u);
  }
}

std::size_t cap_factor(std::uint64_t n_phase) { return n_phase > 1 ? static_cast<std::size_t>((n_phase - 1) / 4) : 0; }

// TauGrid::all: exact per-m sums on the whole record (in memory), pooled over segments.
std::vector<TauPoint> all_taus(const std::vector<std::vector<double>>& segs, bool integrated, Kind kind,
                               double tau0, const std::vector<TauPoint>& octave_ref, double confidence) {
  std::vector<std::vector<double>> phase;
  std::uint64_t ntot = 0;
  for (const auto& s : segs) {
    phase.push_back(integrated ? s : allan::rate_to_phase(s, tau0, s.empty() ? 0.0 : s.front()));
    ntot += phase.back().size();
  }
  std::size_t top = 0;
  for (const auto& x : phase) top = std::max(top, allan::all_factors(kind, x.size()).size());
  const bool quadratic = kind == Kind::mdev || kind == Kind::tdev || kind == Kind::ohdev;
  if (quadratic && static_cast<double>(ntot) * static_cast<double>(top) > 2e10)
    throw RequestError("taus", fmt::format("every tau ('all') with {} costs N^2 ({} points): use a per-decade grid",
                                           allan::kind_name(kind), ntot));
  std::vector<double> sum(top + 1, 0.0);
  std::vector<std::uint64_t> terms(top + 1, 0);
  for (const auto& x : phase) {
    const std::size_t tm = allan::all_factors(kind, x.size()).size();
    std::vector<double> dev;
    if (kind == Kind::oadev) dev = allan::oadev_all_taus(x, tau0);
    for (std::size_t m = 1; m <= tm; ++m) {
      const double d = kind == Kind::oadev ? dev[m - 1] : allan::deviation_phase(x, tau0, kind, m).value_or(0.0);
      const auto t = allan::n_terms(kind, x.size(), m);
      sum[m] += d * d * static_cast<double>(t);
      terms[m] += t;
    }
  }
  // Noise type and EDF: from the octave estimator's alpha (nearest octave); EDF exact for m <= 64 and at
  // octaves, log-log interpolated in between (the EDF is smooth in m).
  const auto alpha_at = [&](std::size_t m) {
    int a = 0;
    double best = 1e300;
    for (const auto& p : octave_ref) {
      const double d = std::fabs(std::log(static_cast<double>(p.m) / static_cast<double>(m)));
      if (d < best) { best = d; a = p.alpha; }
    }
    return a;
  };
  const int dd = allan::kind_diff_order(kind);
  const auto edf_at = [&](std::size_t m) {
    return allan::edf_greenhall(alpha_at(m), dd, m, ntot, allan::kind_overlapping(kind), allan::kind_modified(kind));
  };
  std::vector<TauPoint> out;
  for (std::size_t m = 1; m <= top; ++m) {
    if (terms[m] == 0) continue;
    TauPoint p;
    p.m = m;
    p.tau_s = static_cast<double>(m) * tau0;
    p.dev = std::sqrt(sum[m] / static_cast<double>(terms[m]));
    p.n_terms = terms[m];
    p.alpha = alpha_at(m);
    if (m <= 64) {
      p.edf = edf_at(m);
    } else {
      std::size_t lo = 64;
      while (lo * 2 <= m) lo *= 2;
      const std::size_t hi = lo * 2;
      const double el = edf_at(lo), eh = edf_at(std::min(hi, top));
      if (lo == m || el <= 0 || eh <= 0) {
        p.edf = edf_at(m);
      } else {
        const double f = std::log(static_cast<double>(m) / static_cast<double>(lo)) / std::log(2.0);
        p.edf = std::exp(std::log(el) + f * (std::log(eh) - std::log(el)));
      }
    }
    allan::chi2_bounds(p.dev, p.edf, confidence, p.lo, p.hi);
    out.push_back(p);
  }
  return out;
}

// Averaging factors of the request's grid (the largest are dropped at the end when the record is too
// short for them). A listed tau that is not a whole number of sample intervals is rounded to the
// nearest one, and a note says so.
std::vector<std::size_t> tau_factors(const AllanRequest& q, double tau0, std::vector<std::string>& notes) {
  std::vector<std::size_t> factors;
  switch (q.taus) {
    case TauGrid::octave:
    case TauGrid::all:  // the octave estimator also provides the noise type for every-tau runs
      factors = allan::octave_factors(q.kind, std::size_t{1} << 42);
      break;
    case TauGrid::per_decade: factors = allan::decade_factors(q.kind, std::size_t{1} << 42, q.per_decade); break;
    case TauGrid::list:
      for (double t : q.taus_s) {
        const double m = std::round(t / tau0);
        if (!(m >= 1.0)) {
          notes.push_back(fmt::format("tau {:g} s is shorter than one sample ({:g} s): omitted", t, tau0));
          continue;
        }
        // 0.1 % tolerance: timestamps give tau0 only to the clock's jitter.
        if (std::fabs(m * tau0 - t) > 1e-3 * t)
          notes.push_back(fmt::format("tau {:g} s is not a whole number of sample intervals ({:g} s): used m = {:g}, "
                                      "tau = {:g} s",
                                      t, tau0, m, m * tau0));
        if (std::find(factors.begin(), factors.end(), static_cast<std::size_t>(m)) != factors.end())
          notes.push_back(fmt::format("tau {:g} s gives the same m = {:g} as an earlier tau: computed once", t, m));
        factors.push_back(static_cast<std::size_t>(m));
      }
      break;
  }
  return factors;
}

// Several channels share a 40 MB budget for their exact rings ((d m + 1) doubles each); larger factors
// use the strided (subset) estimator, which only matters for records longer than ~4 m.
std::size_t exact_budget_m(const AllanRequest& q, std::size_t channels) {
  if (q.max_exact_m != 0 || channels <= 1 || allan::kind_modified(q.kind)) return q.max_exact_m;
  const std::size_t d = static_cast<std::size_t>(allan::kind_diff_order(q.kind));
  std::size_t m = std::size_t{1} << 21;
  while (m > 4096 && (d * m + 1) * sizeof(double) * channels > (std::size_t{40} << 20)) m /= 2;
  return m;
}

// Source options of the request: the one reading path with allan's clock policy. A given rate
// replaces the time column (times = index / rate, no gap detection).
io::SourceOptions source_options(const AllanRequest& q, const std::string& column_units) {
  io::SourceOptions o;
  o.check_profile = false;  // allan needs no profile
  o.time.gap_factor = q.gap_factor;
  o.time.probe = detail::kClockProbeSteps;
  o.time_policy = q.time_policy;
  o.splits_time_gaps = true;  // segments at gaps (the time policy rate anchors its times anew there)
  if (q.max_gap_s) o.time.max_gap_ns = static_cast<std::int64_t>(std::llround(*q.max_gap_s * 1e9));
  if (q.rate_hz && q.time_policy == TimeAxisOptions::Duplicates::rate) {
    o.time_column = q.time_column;  // the times rebuilt from the given rate, the logger's checked against them
    o.table_rate_hz = *q.rate_hz;
  } else if (q.rate_hz) {
    o.time_column = "none";
    o.table_rate_hz = *q.rate_hz;
  } else {
    o.time_column = q.time_column;
  }
  o.column_units = column_units;
  o.skip_rows = q.skip_rows;
  return o;
}

// One channel's deviations after the whole record was pushed: the tau grid's policy (skipped taus of a
// list, the cap for long factors, every tau from the kept segments) and the noise fit. Notes about the
// grid are added once, for the first channel.
io::AllanChannelResult channel_result(const AllanRequest& q, const std::string& name, const io::AllanUnit& unit,
                                      StreamingAllan& est, const std::vector<std::vector<double>>& segs,
                                      double tau0, bool first, AllanRun& run) {
  est.set_tau0(tau0);
  io::AllanChannelResult ch;
  ch.name = name;
  ch.unit = unit;
  ch.n = run.rows;
  const std::uint64_t nph = est.phase_points();
  auto pts = est.results(q.confidence);
  if (q.taus == TauGrid::list) {
    for (std::size_t m : est.skipped()) {
      const double t = static_cast<double>(m) * tau0;
      ch.skipped_tau_s.push_back(t);
      if (first)
        run.notes.push_back(fmt::format("tau {:g} s omitted: needs at least {} samples per segment, the record has {}",
                                        t, allan::min_phase_points(q.kind, m), nph));
    }
  } else {
    const std::size_t cap = cap_factor(nph);
    pts.erase(std::remove_if(pts.begin(), pts.end(), [&](const TauPoint& p) { return p.m > cap; }), pts.end());
    if (pts.empty() && first) run.notes.push_back(fmt::format("record too short for any tau ({} samples)", run.rows));
  }
  if (q.taus == TauGrid::all) pts = all_taus(segs, q.integrated, q.kind, tau0, pts, q.confidence);
  ch.points = std::move(pts);
  ch.fit = allan::fit_noise(ch.points);
  return ch;
}

// The channels to analyse: those asked for, else the first column that is not an ignored time column.
std::vector<std::string> channel_names(const AllanRequest& q, const std::vector<std::string>& cols,
                                       const std::optional<TimeColumn>& ignored_time, AllanRun& run) {
  std::vector<std::string> names = q.channels;
  if (names.empty()) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (!ignored_time || i != ignored_time->index) { names.push_back(cols[i]); break; }
    if (names.empty()) throw InputError(run.file, 0, "", "no data column");
    if (cols.size() - (ignored_time ? 1u : 0u) > 1u)
      run.notes.push_back("no channel named: using column '" + names.front() + "'");
  }
  return names;
}

// The sample interval, s, known before the first row is consumed (the rate given, the time axis's
// nominal step judged on its probe, or the file's rate line); gap_s is the time axis's gap threshold, s.
double first_tau0(const AllanRequest& q, bool rate_replaces_time, bool use_time, const TimeAxisCheck* axis,
                  const Source& source, AllanRun& run, double& gap_s) {
  if (rate_replaces_time) {
    run.rate_source = "rate as given";
    return 1.0 / *q.rate_hz;
  }
  if (use_time) {
    if (axis->count() < 3) throw InputError(run.file, 0, axis->field(), "fewer than 3 rows: no sample interval");
    run.bursty_time = axis->bursty();
    gap_s = static_cast<double>(axis->gap_threshold_ns()) * 1e-9;
    run.rate_source = run.bursty_time
                          ? "time column, mean interval (timestamps in bursts: samples taken as evenly spaced)"
                          : "time column, mean interval within segments";
    return axis->nominal_dt_ns() * 1e-9;
  }
  run.rate_source = "the file's '# rate_hz:' line";
  return 1.0 / source.info().rate_hz;
}

}  // namespace

AllanResult allan(const AllanRequest& q) {
  check_request(q);
  const std::string spec = q.file.string();  // a path or any source spec (open_source resolves both)
  auto src = io::open_source(spec, source_options(q, ""));
  AllanRun run;
  run.file = q.file.string();
  run.kind = q.kind;
  run.integrated = q.integrated;
  // With a given rate the time column (if any) is a column of the layout: found by the one list.
  std::vector<std::string> cols;
  for (const auto& c : src->layout().channels) cols.push_back(c.name);
  const bool retimed = io::retime_info(*src) != nullptr;
  const bool rate_replaces_time = q.rate_hz && !retimed;
  const auto ignored_time = rate_replaces_time ? find_time_column(cols, q.time_column) : std::nullopt;
  const std::vector<std::string> names = channel_names(q, cols, ignored_time, run);
  std::vector<io::AllanUnit> unit;
  for (const auto& n : names) unit.push_back(*io::allan_unit(n, q.unit));
  // A unit given for the channels is their unit in the reader too (range and plausibility checks);
  // integrated input is a phase, checked by its name's unit only.
  if (!q.unit.empty() && !q.integrated) {
    std::string cu;
    for (const auto& n : names) cu += (cu.empty() ? "" : ",") + n + "=" + q.unit;
    src = io::open_source(spec, source_options(q, cu));
  }
  io::ChannelSelection sel;
  sel.channels = names;
  io::ChannelStream stream(std::move(src), sel);
  const bool use_time = !rate_replaces_time && stream.source().info().time_source.rfind("column ", 0) == 0;
  if (ignored_time)
    run.notes.push_back("sample rate given: time column '" + ignored_time->name + "' ignored (no gap detection)");

  io::ChannelColumns block;
  const bool more = stream.next_block(block, kReadRows);  // the clock is judged on the probe before any row arrives
  const TimeAxisCheck* axis = stream.source().time_axis();
  double gap_s = 0.0;
  const double tau0_guess = first_tau0(q, rate_replaces_time, use_time, axis, stream.source(), run, gap_s);
  allan::StreamOptions so;
  so.kind = q.kind;
  so.tau0_s = tau0_guess;
  so.factors = tau_factors(q, tau0_guess, run.notes);
  so.max_exact_m = exact_budget_m(q, names.size());
  // Reading on a thread of its own pays when a second core is free for it; the estimators then keep to
  // one thread on a 2-core machine.
  const unsigned cores = usable_cores();
  const bool pipe = cores >= 2;
  so.threads = pipe && cores < 3 ? 1 : std::min(cores, 2U);
  std::vector<StreamingAllan> est;
  for (std::size_t c = 0; c < names.size(); ++c) est.emplace_back(so);

  const bool keep_all = q.taus == TauGrid::all;
  std::vector<std::vector<std::vector<double>>> segs(names.size(), std::vector<std::vector<double>>(1));
  // Rows [b, e) of the unit, all in one segment.
  const auto push = [&](const PushUnit& u, std::size_t b, std::size_t e) {
    if (e <= b) return;
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::span<const double> y(u.values[c].data() + b, e - b);
      if (q.integrated) est[c].push_phase(y);
      else est[c].push_rate(y);
      if (keep_all) segs[c].back().insert(segs[c].back().end(), y.begin(), y.end());
    }
  };
  // Gaps come from the one time-axis check (gap_before of each unit); the rate is the mean interval
  // within the segments.
  std::int64_t t_prev = 0, seg_t0 = 0, duration_ns = 0;
  std::uint64_t seg_rows = 0, intervals = 0;
  const auto close_segment = [&] {
    if (seg_rows > 1) {
      intervals += seg_rows - 1;
      duration_ns += t_prev - seg_t0;
    }
  };
  // Piece p of the unit (the rows between two gaps) joins the current segment.
  const auto account = [&](const PushUnit& u, std::size_t p) {
    const std::size_t b = u.piece_begin(p), e = u.piece_end(p);
    if (e <= b) return;
    if (seg_rows == 0) seg_t0 = u.t_first[p];
    seg_rows += e - b;
    t_prev = u.t_last[p];
  };
  std::vector<std::uint64_t> clipped(names.size(), 0);
  // One unit of rows into the estimators (feed_units).
  const auto consume = [&](const PushUnit& u) {
    for (std::size_t c = 0; c < names.size(); ++c) clipped[c] += u.clipped[c];
    std::size_t b = 0;
    if (use_time) {
      for (std::size_t p = 0; p < u.gap_before.size(); ++p) {
        const std::size_t g = u.gap_before[p];
        push(u, b, g);
        account(u, p);
        const TimeGap& tg = u.gaps[p];
        run.gaps.push_back({static_cast<double>(tg.t_ns) * 1e-9, static_cast<double>(tg.dt_ns) * 1e-9, tg.line});
        close_segment();
        for (auto& e : est) e.break_segment();
        if (keep_all)
          for (auto& sg : segs) sg.emplace_back();
        seg_rows = 0;
        ++run.segments;
        b = g;
      }
      account(u, u.gap_before.size());
    }
    push(u, b, u.rows);
    const std::uint64_t before = run.rows;
    run.rows += u.rows;
    if (q.progress && (before >> 20) != (run.rows >> 20)) q.progress("rows", run.rows, 0);
  };
  if (more) {
    PushReader reader(stream, std::move(block), names.size());
    feed_units(reader, pipe, consume);
  }
  if (run.rows < 2) throw InputError(run.file, 0, names.front(), "fewer than 2 samples");
  double tau0 = tau0_guess;
  if (use_time) {
    close_segment();
    if (intervals > 0 && duration_ns > 0) tau0 = static_cast<double>(duration_ns) * 1e-9 / static_cast<double>(intervals);
  }
  run.rate_hz = 1.0 / tau0;
  if (const io::RetimeInfo* rt = io::retime_info(stream.source())) {
    run.rate_source = "times rebuilt from the rate (time policy rate), mean interval within segments";
    run.notes.push_back(io::retime_note(*rt));
  }
  if (!run.gaps.empty())
    run.notes.push_back(fmt::format("{} gap(s) in time (step > {:.6g} s): the record was split into {} segments; "
                                    "no difference spans a gap, the sums of the segments are combined",
                                    run.gaps.size(), gap_s, run.segments));

  for (std::size_t c = 0; c < names.size(); ++c) {
    run.channels.push_back(channel_result(q, names[c], unit[c], est[c], segs[c], tau0, c == 0, run));
    run.channels.back().clipped = clipped[c];
    // A clipped count is not a measurement: say so beside the deviations it entered.
    if (clipped[c] > 0)
      run.notes.push_back(fmt::format("{}: {} of {} samples clipped (at an ADC rail or flagged saturated); they are in "
                                      "the estimate", names[c], clipped[c], run.rows));
  }
  return run;
}

}  // namespace memsnav::app
