// Streaming Allan-family estimator: a cascade of power-of-two strides. Stride s keeps, for the current
// segment, the phase every s-th point (P) and, for the modified kinds, sums of s consecutive phase
// points (B), each in a short linear ring. A level (factor m = r * s) reads lags r on its stride's
// rings. Stride 2s is fed from stride s (P: every other value, B: pairwise sums), so all strides
// together cost about two operations per input sample beyond the per-level sums.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memsnav/allan/allan.hpp"

namespace memsnav::allan {
namespace {

struct Ring {
  std::vector<double> v;
  std::uint64_t off = 0;  // segment index of v[0]
  std::uint64_t end() const { return off + v.size(); }
  const double* base() const { return v.data() - off; }  // base()[k] for k in [off, end)
  void trim(std::size_t keep) {
    const std::size_t slack = std::max<std::size_t>(keep, 4096);
    if (v.size() > keep + slack) {
      const std::size_t drop = v.size() - keep;
      v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(drop));
      off += drop;
    }
  }
  void clear() { v.clear(); off = 0; }
};

// sum over k in [k0, k1) of (p[k] - 2 p[k-r] + p[k-2r])^2, four partial sums for speed.
double sum_d2(const double* p, std::uint64_t k0, std::uint64_t k1, std::uint64_t r) {
  double a[4] = {0.0, 0.0, 0.0, 0.0};
  std::uint64_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    for (std::uint64_t j = 0; j < 4; ++j) {
      const double d = p[k + j] - 2.0 * p[k + j - r] + p[k + j - 2 * r];
      a[j] += d * d;
    }
  }
  for (; k < k1; ++k) {
    const double d = p[k] - 2.0 * p[k - r] + p[k - 2 * r];
    a[0] += d * d;
  }
  return (a[0] + a[1]) + (a[2] + a[3]);
}

double sum_d3(const double* p, std::uint64_t k0, std::uint64_t k1, std::uint64_t r) {
  double a[4] = {0.0, 0.0, 0.0, 0.0};
  std::uint64_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    for (std::uint64_t j = 0; j < 4; ++j) {
      const double d = p[k + j] - 3.0 * p[k + j - r] + 3.0 * p[k + j - 2 * r] - p[k + j - 3 * r];
      a[j] += d * d;
    }
  }
  for (; k < k1; ++k) {
    const double d = p[k] - 3.0 * p[k - r] + 3.0 * p[k - 2 * r] - p[k - 3 * r];
    a[0] += d * d;
  }
  return (a[0] + a[1]) + (a[2] + a[3]);
}

struct Level {
  std::size_t m_req = 0, m = 0, r = 0, stride_idx = 0;
  double sum = 0.0;
  std::uint64_t terms = 0;
  // modified kinds: window sums of r consecutive B values, W[k] covers B[k-r+1..k]
  Ring w;
  double wrun = 0.0;
  // noise identification on the phase decimated by m: d = 0..3 differences
  Lag1Sums lag[4];
  double prev[3] = {0.0, 0.0, 0.0};
  std::uint64_t nz = 0;  // decimated points this segment
};

struct Stride {
  std::uint64_t s = 1;
  Ring p, b;
  std::size_t keep_p = 1, keep_b = 1;
  // feeding the next stride
  bool half_b = false;
  double b_acc = 0.0;
};

}  // namespace

struct StreamingAllan::Impl {
  StreamOptions opt;
  std::vector<Level> levels;
  std::vector<Stride> strides;
  bool modified = false;
  int input = 0;  // 0 none yet, 1 rate, 2 phase
  bool have_ref = false;
  double y_ref = 0.0;
  double x_last = 0.0;         // running phase (rate input)
  bool seg_started = false;    // rate input: x_0 of the segment emitted
  std::uint64_t points = 0;
  std::uint64_t seg_points = 0;
  std::vector<double> scratch;

  explicit Impl(StreamOptions o) : opt(std::move(o)) {
    if (!(opt.tau0_s > 0.0)) throw std::invalid_argument("StreamingAllan: tau0_s must be > 0");
    if (opt.max_exact_m < 1) throw std::invalid_argument("StreamingAllan: max_exact_m must be >= 1");
    modified = kind_modified(opt.kind);
    std::sort(opt.factors.begin(), opt.factors.end());
    opt.factors.erase(std::unique(opt.factors.begin(), opt.factors.end()), opt.factors.end());
    for (std::size_t mreq : opt.factors) {
      if (mreq == 0) throw std::invalid_argument("StreamingAllan: factor 0");
      Level lv;
      lv.m_req = mreq;
      std::size_t si = 0;
      std::uint64_t s = 1;
      while ((mreq + s / 2) / s > opt.max_exact_m) { s *= 2; ++si; }
      lv.r = std::max<std::size_t>(1, (mreq + s / 2) / s);
      lv.m = lv.r * s;
      lv.stride_idx = si;
      levels.push_back(std::move(lv));
    }
    std::size_t nstr = 0;
    for (const auto& lv : levels) nstr = std::max(nstr, lv.stride_idx + 1);
    strides.resize(std::max<std::size_t>(nstr, 1));
    for (std::size_t i = 0; i < strides.size(); ++i) strides[i].s = std::uint64_t{1} << i;
    const std::size_t d = static_cast<std::size_t>(kind_diff_order(opt.kind));
    for (const auto& lv : levels) {
      auto& st = strides[lv.stride_idx];
      st.keep_p = std::max(st.keep_p, (modified ? 2 : d) * lv.r + 1);
      st.keep_b = std::max(st.keep_b, lv.r + 1);
    }
  }

  void process_p(std::size_t si, std::uint64_t k0) {
    Stride& st = strides[si];
    const double* p = st.p.base();
    const std::uint64_t k1 = st.p.end();
    for (auto& lv : levels) {
      if (lv.stride_idx != si) continue;
      const std::uint64_t r = lv.r;
      switch (opt.kind) {
        case Kind::oadev: {
          const std::uint64_t a = std::max(k0, 2 * r);
          if (a < k1) { lv.sum += sum_d2(p, a, k1, r); lv.terms += k1 - a; }
          break;
        }
        case Kind::ohdev: {
          const std::uint64_t a = std::max(k0, 3 * r);
          if (a < k1) { lv.sum += sum_d3(p, a, k1, r); lv.terms += k1 - a; }
          break;
        }
        case Kind::adev:
        case Kind::hdev: {
          const std::uint64_t lagn = opt.kind == Kind::adev ? 2 : 3;
          std::uint64_t a = std::max(k0, lagn * r);
          a = (a + r - 1) / r * r;  // non-overlapping: k multiple of r
          for (std::uint64_t k = a; k < k1; k += r) {
            const double dd = lagn == 2 ? p[k] - 2.0 * p[k - r] + p[k - 2 * r]
                                        : p[k] - 3.0 * p[k - r] + 3.0 * p[k - 2 * r] - p[k - 3 * r];
            lv.sum += dd * dd;
            ++lv.terms;
          }
          break;
        }
        default: break;  // modified kinds are summed in process_b
      }
      // noise identification series: phase every m (local copies: the compiler cannot keep the
      // sums in registers through the Level reference)
      const std::uint64_t a = (k0 + r - 1) / r * r;
      if (a < k1) {
        Lag1Sums lag[4] = {lv.lag[0], lv.lag[1], lv.lag[2], lv.lag[3]};
        double prev[3] = {lv.prev[0], lv.prev[1], lv.prev[2]};
        std::uint64_t nz = lv.nz;
        for (std::uint64_t k = a; k < k1; k += r) {
          double z = p[k];
          lag[0].add(z);
          for (int dd = 0; dd < 3; ++dd) {
            if (nz <= static_cast<std::uint64_t>(dd)) { prev[dd] = z; break; }
            const double nzv = z - prev[dd];
            prev[dd] = z;
            z = nzv;
            lag[dd + 1].add(z);
          }
          ++nz;
        }
        for (int i = 0; i < 4; ++i) lv.lag[i] = lag[i];
        for (int i = 0; i < 3; ++i) lv.prev[i] = prev[i];
        lv.nz = nz;
      }
    }
  }

  void process_b(std::size_t si, std::uint64_t k0) {
    Stride& st = strides[si];
    const double* b = st.b.base();
    const std::uint64_t k1 = st.b.end();
    for (auto& lv : levels) {
      if (lv.stride_idx != si) continue;
      const std::uint64_t r = lv.r;
      for (std::uint64_t k = k0; k < k1; ++k) {
        // W[k] = sum of B[k-r+1..k]; recomputed exactly every 64 r values to bound rounding drift.
        if (k + 1 < r) { lv.wrun += b[k]; continue; }
        if (k + 1 == r || (k % (64 * r)) == 0) {
          double w = 0.0;
          for (std::uint64_t q = k + 1 - r; q <= k; ++q) w += b[q];
          lv.wrun = w;
        } else {
          lv.wrun += b[k] - b[k - r];
        }
        if (lv.w.v.empty()) lv.w.off = k;
        lv.w.v.push_back(lv.wrun);
        if (k >= 3 * r - 1) {
          const double* w = lv.w.base();
          const double dd = w[k] - 2.0 * w[k - r] + w[k - 2 * r];
          lv.sum += dd * dd;
          ++lv.terms;
        }
      }
      lv.w.trim(2 * r + 1);
    }
  }

  // Append values to stride si (P always; B for the modified kinds) and cascade to the next stride.
  void feed(std::size_t si, std::span<const double> pv, std::span<const double> bv) {
    Stride& st = strides[si];
    const std::uint64_t kp0 = st.p.end();
    const std::uint64_t kb0 = st.b.end();
    st.p.v.insert(st.p.v.end(), pv.begin(), pv.end());
    if (modified) st.b.v.insert(st.b.v.end(), bv.begin(), bv.end());
    process_p(si, kp0);
    if (modified) process_b(si, kb0);
    if (si + 1 < strides.size()) {
      std::vector<double> np, nb;
      np.reserve(pv.size() / 2 + 1);
      for (std::uint64_t k = kp0; k < st.p.end(); ++k)
        if (k % 2 == 0) np.push_back(st.p.base()[k]);
      if (modified) {
        nb.reserve(bv.size() / 2 + 1);
        for (std::uint64_t k = kb0; k < st.b.end(); ++k) {
          if (!st.half_b) { st.b_acc = st.b.base()[k]; st.half_b = true; }
          else { nb.push_back(st.b_acc + st.b.base()[k]); st.half_b = false; }
        }
      }
      st.p.trim(st.keep_p);
      if (modified) st.b.trim(st.keep_b);
      if (!np.empty() || !nb.empty()) feed(si + 1, np, nb);
    } else {
      st.p.trim(st.keep_p);
      if (modified) st.b.trim(st.keep_b);
    }
  }

  void push_phase_block(std::span<const double> x) {
    points += x.size();
    seg_points += x.size();
    feed(0, x, x);
  }

  void reset_segment() {
    for (auto& st : strides) { st.p.clear(); st.b.clear(); st.half_b = false; st.b_acc = 0.0; }
    for (auto& lv : levels) {
      lv.w.clear();
      lv.wrun = 0.0;
      lv.nz = 0;
    }
    seg_started = false;
    x_last = 0.0;
    seg_points = 0;
  }
};

StreamingAllan::StreamingAllan(StreamOptions opt) : impl_(new Impl(std::move(opt))) {}
StreamingAllan::~StreamingAllan() { delete impl_; }
StreamingAllan::StreamingAllan(StreamingAllan&& o) noexcept : impl_(o.impl_) { o.impl_ = nullptr; }
StreamingAllan& StreamingAllan::operator=(StreamingAllan&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}

void StreamingAllan::push_phase(std::span<const double> x) {
  if (impl_->input == 1) throw std::logic_error("StreamingAllan: rate and phase input mixed");
  impl_->input = 2;
  impl_->push_phase_block(x);
}

void StreamingAllan::push_rate(std::span<const double> y) {
  Impl& im = *impl_;
  if (im.input == 2) throw std::logic_error("StreamingAllan: rate and phase input mixed");
  im.input = 1;
  if (y.empty()) return;
  if (!im.have_ref) { im.y_ref = y[0]; im.have_ref = true; }
  // Phase in units of y * tau0 (scaled at the end): x_{i+1} = x_i + (y_i - y_ref).
  constexpr std::size_t kChunk = 8192;
  auto& sc = im.scratch;
  std::size_t i = 0;
  while (i < y.size()) {
    sc.clear();
    if (!im.seg_started) { sc.push_back(0.0); im.x_last = 0.0; im.seg_started = true; }
    const std::size_t n = std::min(kChunk, y.size() - i);
    double x = im.x_last;
    for (std::size_t j = 0; j < n; ++j) {
      x += y[i + j] - im.y_ref;
      sc.push_back(x);
    }
    im.x_last = x;
    im.push_phase_block(sc);
    i += n;
  }
}

void StreamingAllan::break_segment() {
  impl_->reset_segment();
  // Lag-1 pairs must not straddle the gap: mark each series so the next add() does not pair.
  for (auto& lv : impl_->levels)
    for (auto& l : lv.lag) l.cut = true;
}

void StreamingAllan::set_tau0(double tau0_s) {
  if (!(tau0_s > 0.0)) throw std::invalid_argument("StreamingAllan: tau0_s must be > 0");
  impl_->opt.tau0_s = tau0_s;
}
double StreamingAllan::tau0() const { return impl_->opt.tau0_s; }

std::uint64_t StreamingAllan::phase_points() const { return impl_->points; }

std::size_t StreamingAllan::state_bytes() const {
  std::size_t b = sizeof(Impl);
  for (const auto& st : impl_->strides) b += (st.p.v.capacity() + st.b.v.capacity()) * sizeof(double);
  for (const auto& lv : impl_->levels) b += sizeof(Level) + lv.w.v.capacity() * sizeof(double);
  return b;
}

std::vector<std::size_t> StreamingAllan::skipped() const {
  std::vector<std::size_t> out;
  for (const auto& lv : impl_->levels)
    if (lv.terms == 0) out.push_back(lv.m_req);
  return out;
}

namespace {
// Noise ID at one level: lag-1 autocorrelation of the phase series, differenced until delta < 0.25;
// falls back to the B1 ratio when fewer than 30 decimated points exist. Returns alpha (S_y ~ f^alpha).
int identify(const Level& lv, int dmax) {
  if (lv.lag[0].n >= 30) {
    for (int d = 0; d <= dmax; ++d) {
      const auto r1 = lv.lag[d].r1();
      if (!r1) break;
      const double delta = *r1 / (1.0 + *r1);
      if (delta < 0.25 || d == dmax) {
        const double p = -2.0 * (delta + d);
        const int alpha = static_cast<int>(std::lround(p)) + 2;
        return std::clamp(alpha, -2, 2);
      }
    }
  }
  // B1 = (standard variance of the m-averages) / (Allan variance), both from the differenced sums.
  const Lag1Sums& l1 = lv.lag[1];
  const Lag1Sums& l2 = lv.lag[2];
  if (l1.n >= 3 && l2.n >= 2) {
    const double n1 = static_cast<double>(l1.n);
    const double var = (l1.ss - l1.s * l1.s / n1) / (n1 - 1.0);
    const double avar = l2.ss / (2.0 * static_cast<double>(l2.n));
    if (avar > 0.0) {
      const double b1 = var / avar;
      int best = 0;
      double bestd = 1e300;
      for (int alpha = 0; alpha >= -2; --alpha) {
        const double th = b1_theory(n1, static_cast<double>(-alpha - 1));
        const double dist = std::fabs(std::log(b1 / th));
        if (dist < bestd) { bestd = dist; best = alpha; }
      }
      return best;
    }
  }
  return 0;
}
}  // namespace

std::vector<TauPoint> StreamingAllan::results(double confidence) const {
  const Impl& im = *impl_;
  std::vector<TauPoint> out;
  const double scale = im.input == 1 ? 1.0 : 1.0 / im.opt.tau0_s;  // d in units of y*tau0 -> y
  const int d = kind_diff_order(im.opt.kind);
  for (const auto& lv : im.levels) {
    if (lv.terms == 0) continue;
    TauPoint tp;
    tp.m = lv.m;
    tp.tau_s = static_cast<double>(lv.m) * im.opt.tau0_s;
    tp.n_terms = lv.terms;
    const double md = static_cast<double>(lv.m);
    const double t = static_cast<double>(lv.terms);
    double var = 0.0;
    switch (im.opt.kind) {
      case Kind::adev:
      case Kind::oadev: var = lv.sum / (2.0 * t * md * md); break;
      case Kind::hdev:
      case Kind::ohdev: var = lv.sum / (6.0 * t * md * md); break;
      case Kind::mdev:
      case Kind::tdev: var = lv.sum / (2.0 * t * md * md * md * md); break;
    }
    double dev = std::sqrt(var) * scale;
    if (im.opt.kind == Kind::tdev) dev = tp.tau_s * dev / std::sqrt(3.0);
    tp.dev = dev;
    tp.exact = (lv.r == lv.m) || !kind_overlapping(im.opt.kind);
    tp.alpha = identify(lv, d);
    // EDF with the equivalent contiguous length: the one whose term count equals this estimator's
    // term count at full overlap (segments and strides reduce it).
    const std::size_t ss = lv.m / lv.r;
    const std::size_t tt = static_cast<std::size_t>(lv.terms);
    const std::size_t dm = static_cast<std::size_t>(d) * lv.m;
    std::size_t n_eq = 0;
    if (kind_modified(im.opt.kind)) n_eq = tt * ss + 3 * lv.m - 1;
    else if (kind_overlapping(im.opt.kind)) n_eq = tt * ss + dm;
    else n_eq = (tt + static_cast<std::size_t>(d) - 1) * lv.m + 1;
    tp.edf = edf_greenhall(tp.alpha, d, lv.m, n_eq, kind_overlapping(im.opt.kind), kind_modified(im.opt.kind));
    chi2_bounds(tp.dev, tp.edf, confidence, tp.lo, tp.hi);
    out.push_back(tp);
  }
  return out;
}

}  // namespace memsnav::allan
