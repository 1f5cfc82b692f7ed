// Streaming Allan-family estimator: a cascade of power-of-two strides. Stride s keeps, for the current
// segment, the phase every s-th point (P) and, for the modified kinds, sums of s consecutive phase
// points (B), each in a circular buffer (Ring) holding only the lags the levels need. A level (factor
// m = r * s) reads lags r on its stride's rings. Stride 2s is fed from stride s (P: every other value,
// B: pairwise sums). Factors up to max_exact_m live on stride 1 and are exact; the inner sums run on
// contiguous runs of the rings through vectorised kernels (kernels.cpp), so a level costs about one
// vector operation per 8 samples plus one pass of its far lag through the cache.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <thread>
#include <utility>

#include "kernels.hpp"
#include "memsnav/allan/allan.hpp"
#include "memsnav/core/cores.hpp"
#include "ring.hpp"

namespace memsnav::allan {
namespace {

using detail::kChunk;
using detail::kMaxBatch;
using detail::lag_add_block;
using detail::Ring;
using detail::ring_sum;
constexpr std::size_t kSub = 8192;            // levels run in turn over sub-blocks: far lags stay in cache

struct Level {
  std::size_t m_req = 0, m = 0, r = 0, stride_idx = 0;
  double sum = 0.0;
  std::uint64_t terms = 0;
  // modified kinds: window sums of r consecutive B values, W[k] covers B[k-r+1..k]
  Ring w;
  double wrun = 0.0;
  // noise identification on the phase decimated by m: d = 0..3 differences
  Lag1Sums lag[4];
  double hist[4] = {0.0, 0.0, 0.0, 0.0};  // last four decimated phase points of the segment
  std::uint64_t nz = 0;  // decimated points this segment
};

struct Stride {  // stride s = 2^index: phase every s-th point (p), sums of s phase points (b)
  Ring p, b;
  // feeding the next stride
  bool half_b = false;
  double b_acc = 0.0;
};

// Waits until a.load() != old: spins briefly first (a hand-off every 65536 samples, so a futex sleep
// and wake-up per batch would cost more than the work it waits for on a virtual machine).
void wait_change(const std::atomic<std::uint64_t>& a, std::uint64_t old) {
  for (int i = 0; i < 20000; ++i) {
    if (a.load(std::memory_order_acquire) != old) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  while (a.load(std::memory_order_acquire) == old) a.wait(old);
}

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
  std::vector<double> scratch, wbuf;  // rate->phase (modified kinds), W batch
  struct Scratch {
    std::vector<double> zext;  // noise-ID series with its four-point history
  };
  Scratch sc[2];
  // Stride-0 levels are split between this thread and one worker: levels [0, split) here, the rest
  // there. Each level's sums are computed the same way whichever thread runs it, so results do not
  // depend on the split, which follows the measured cost per level.
  std::vector<std::size_t> lv0;      // indices of the stride-0 levels
  std::vector<double> cost;          // smoothed seconds per batch, per stride-0 level
  std::size_t split = 0;
  std::thread worker;
  std::atomic<std::uint64_t> go{0}, done{0};
  std::uint64_t job_k0 = 0, job_k1 = 0;
  bool stop = false;
  std::exception_ptr failure;  // set by the worker, rethrown here

  ~Impl() {
    if (worker.joinable()) {
      stop = true;
      go.fetch_add(1);
      go.notify_one();
      worker.join();
    }
  }

  explicit Impl(StreamOptions o) : opt(std::move(o)) {
    if (!(opt.tau0_s > 0.0)) throw std::invalid_argument("StreamingAllan: tau0_s must be > 0");
    modified = kind_modified(opt.kind);
    if (opt.max_exact_m == 0) opt.max_exact_m = modified ? (std::size_t{1} << 15) : (std::size_t{1} << 21);
    if (opt.max_strided_r < 1) throw std::invalid_argument("StreamingAllan: max_strided_r must be >= 1");
    const std::size_t rmax = std::min(opt.max_strided_r, opt.max_exact_m);
    std::sort(opt.factors.begin(), opt.factors.end());
    opt.factors.erase(std::unique(opt.factors.begin(), opt.factors.end()), opt.factors.end());
    for (std::size_t mreq : opt.factors) {
      if (mreq == 0) throw std::invalid_argument("StreamingAllan: factor 0");
      Level lv;
      lv.m_req = mreq;
      std::size_t si = 0;
      std::uint64_t s = 1;
      if (mreq > opt.max_exact_m)
        while (s < 2 || (mreq + s / 2) / s > rmax) { s *= 2; ++si; }
      lv.r = std::max<std::size_t>(1, static_cast<std::size_t>((mreq + s / 2) / s));
      lv.m = lv.r * s;
      lv.stride_idx = si;
      levels.push_back(std::move(lv));
    }
    std::size_t nstr = 0;
    for (const auto& lv : levels) nstr = std::max(nstr, lv.stride_idx + 1);
    strides.resize(std::max<std::size_t>(nstr, 1));
    const std::size_t d = static_cast<std::size_t>(kind_diff_order(opt.kind));
    for (auto& lv : levels) {
      auto& st = strides[lv.stride_idx];
      st.p.configure((modified ? 2 : d) * lv.r + 1);
      if (modified) {
        st.b.configure(lv.r + 1);
        lv.w.configure(2 * lv.r + 1);
      }
    }
    std::vector<std::size_t> batch(strides.size(), kMaxBatch);
    for (std::size_t i = 1; i < strides.size(); ++i)
      batch[i] = (batch[i - 1] + 1) / 2;  // the next stride gets every other value (or pairwise sums)
    for (std::size_t i = 0; i < strides.size(); ++i) {
      strides[i].p.set_max_batch(batch[i]);
      strides[i].b.set_max_batch(batch[i]);
    }
    for (auto& lv : levels) lv.w.set_max_batch(batch[lv.stride_idx]);
    for (std::size_t i = 0; i < levels.size(); ++i)
      if (levels[i].stride_idx == 0) lv0.push_back(i);
    cost.assign(lv0.size(), 0.0);
    split = lv0.size();
    threads = opt.threads == 0 ? std::min(2U, usable_cores()) : opt.threads;
  }
  unsigned threads = 1;

  void worker_loop() {
    std::uint64_t seen = 0;
    for (;;) {
      wait_change(go, seen);
      seen = go.load();
      if (stop) return;
      try {
        run_levels(split, lv0.size(), job_k0, job_k1, sc[1]);
      } catch (...) {
        failure = std::current_exception();
      }
      done.store(seen);
      done.notify_one();
    }
  }

  // Levels lv0[b..e) over the new stride-0 points [k0, k1), sub-block by sub-block.
  void run_levels(std::size_t b, std::size_t e, std::uint64_t k0, std::uint64_t k1, Scratch& s) {
    const Ring& P = strides[0].p;
    for (std::size_t j = b; j < e; ++j) {
      const auto t0 = std::chrono::steady_clock::now();
      Level& lv = levels[lv0[j]];
      for (std::uint64_t a = k0; a < k1; a += kSub) level_p(lv, P, a, std::min<std::uint64_t>(a + kSub, k1), s);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cost[j] = cost[j] == 0.0 ? dt : 0.8 * cost[j] + 0.2 * dt;
    }
  }

  // Noise identification series of one level for the new phase points [k0, k1) of its stride.
  void update_noise_id(Level& lv, const Ring& P, std::uint64_t k0, std::uint64_t k1, Scratch& sc_) {
    const std::uint64_t r = lv.r;
    const std::uint64_t a = (k0 + r - 1) / r * r;
    if (a >= k1) return;
    const auto cnt = static_cast<std::size_t>((k1 - a + r - 1) / r);
    const std::uint64_t before = lv.nz;  // values of series 0 before this block in the segment
    lv.nz += cnt;
    bool cut = false;
    for (const auto& l : lv.lag) cut = cut || l.cut;
    const bool fast = before >= 4 && !cut;
    // e: the four previous decimated points, then the block's points
    const double* e = nullptr;
    const double* pd = P.data();
    std::size_t i = P.idx(a);
    if (fast && r == 1 && a >= P.first() + 4 && i >= 4 && i + cnt <= P.cap()) {
      e = pd + i - 4;  // contiguous in the ring, history included
    } else {
      auto& z = sc_.zext;
      z.resize(cnt + 4);
      std::memcpy(z.data(), lv.hist, sizeof(lv.hist));
      if (r == 1) {
        for (std::size_t j = 0; j < cnt;) {
          const std::size_t run = std::min(cnt - j, P.cap() - i);
          std::memcpy(z.data() + 4 + j, pd + i, run * sizeof(double));
          j += run;
          i = 0;
        }
      } else {
        const auto rs = static_cast<std::size_t>(r);
        for (std::size_t j = 0; j < cnt; ++j, i = P.step(i, rs)) z[4 + j] = pd[i];
      }
      e = z.data();
    }
    if (fast) {
      // Steady state: every series has a previous value in this segment; one fused pass.
      double s[4] = {}, ss[4] = {}, s1[4] = {};
      detail::lag_sums_chain(e, cnt, s, ss, s1);
      const double* q = e + cnt + 3;  // last point
      const double d1 = q[0] - q[-1], d1p = q[-1] - q[-2], d1pp = q[-2] - q[-3];
      const double d2 = d1 - d1p, d2p = d1p - d1pp;
      const double last[4] = {q[0], d1, d2, d2 - d2p};
      for (int d = 0; d < 4; ++d) {
        Lag1Sums& l = lv.lag[d];
        // every new value pairs with its predecessor: left members = previous last + all new but the last
        l.sl += l.last + s[d] - last[d];
        l.sr += s[d];
        l.pairs += cnt;
        l.s += s[d]; l.ss += ss[d]; l.s1 += s1[d];
        l.last = last[d];
        l.n += cnt;
      }
    } else {
      // Segment start: series d starts at the segment's d-th point (per-value rule of Lag1Sums::add).
      const std::size_t h = static_cast<std::size_t>(std::min<std::uint64_t>(before, 4));
      std::vector<double> cur(e + 4 - h, e + 4 + cnt);
      std::size_t first_new = h;  // index in cur of the first new value of the series
      for (int d = 0; d < 4; ++d) {
        if (first_new < cur.size()) lag_add_block(lv.lag[d], cur.data() + first_new, cur.size() - first_new);
        if (cur.size() < 2) break;
        std::vector<double> nx(cur.size() - 1);
        detail::diff(cur.data(), cur.size(), nx.data());
        cur.swap(nx);
        first_new = first_new > 0 ? first_new - 1 : 0;
      }
    }
    std::memcpy(lv.hist, e + cnt, sizeof(lv.hist));  // the last four decimated points
  }

  // One level's sums over the new points [k0, k1) of its stride's phase ring.
  void level_p(Level& lv, const Ring& P, std::uint64_t k0, std::uint64_t k1, Scratch& sc_) {
    const std::uint64_t r = lv.r;
    switch (opt.kind) {
      case Kind::oadev:
      case Kind::ohdev: {
        const int order = opt.kind == Kind::oadev ? 2 : 3;
        const std::uint64_t a = std::max(k0, static_cast<std::uint64_t>(order) * r);
        if (a < k1) { lv.sum += ring_sum(P, a, k1, r, order); lv.terms += k1 - a; }
        break;
      }
      case Kind::adev:
      case Kind::hdev: {
        const std::uint64_t lagn = opt.kind == Kind::adev ? 2 : 3;
        std::uint64_t a = std::max(k0, lagn * r);
        a = (a + r - 1) / r * r;  // non-overlapping: k multiple of r
        if (a >= k1) break;
        const double* b = P.data();
        std::size_t i0 = P.idx(a), i1 = P.back(i0, r), i2 = P.back(i0, 2 * r), i3 = P.back(i0, 3 * r);
        const auto rs = static_cast<std::size_t>(r);
        for (std::uint64_t k = a; k < k1; k += r) {
          const double dd = lagn == 2 ? b[i0] - 2.0 * b[i1] + b[i2] : b[i0] - 3.0 * b[i1] + 3.0 * b[i2] - b[i3];
          lv.sum += dd * dd;
          ++lv.terms;
          i0 = P.step(i0, rs); i1 = P.step(i1, rs); i2 = P.step(i2, rs); i3 = P.step(i3, rs);
        }
        break;
      }
      default: break;  // modified kinds are summed in process_b
    }
    update_noise_id(lv, P, k0, k1, sc_);
  }

  void process_p(std::size_t si, std::uint64_t k0) {
    const Ring& P = strides[si].p;
    const std::uint64_t k1 = P.end();
    if (si > 0) {
      for (auto& lv : levels)
        if (lv.stride_idx == si) level_p(lv, P, k0, k1, sc[0]);
      return;
    }
    const bool parallel = threads > 1 && lv0.size() >= 2 && k1 - k0 >= 4 * kSub;
    if (!parallel) {
      run_levels(0, lv0.size(), k0, k1, sc[0]);
      return;
    }
    if (!worker.joinable()) {
      split = lv0.size() / 2;
      worker = std::thread([this] { worker_loop(); });
    }
    job_k0 = k0;
    job_k1 = k1;
    const std::uint64_t gen = go.fetch_add(1) + 1;
    go.notify_one();
    run_levels(0, split, k0, k1, sc[0]);
    for (std::uint64_t d = done.load(); d != gen; d = done.load()) wait_change(done, d);
    if (failure) std::rethrow_exception(std::exchange(failure, nullptr));
    // move the split towards equal measured cost on both sides
    double total = 0.0;
    for (double c : cost) total += c;
    double acc = 0.0;
    std::size_t best = 1;
    double best_gap = 1e300;
    for (std::size_t j = 1; j < lv0.size(); ++j) {
      acc += cost[j - 1];
      const double gap = std::fabs(2.0 * acc - total);
      if (gap < best_gap) { best_gap = gap; best = j; }
    }
    split = best;
  }

  void process_b(std::size_t si, std::uint64_t k0) {
    Stride& st = strides[si];
    const Ring& B = st.b;
    const std::uint64_t k1 = B.end();
    for (auto& lv : levels) {
      if (lv.stride_idx != si) continue;
      const std::uint64_t r = lv.r;
      // W[k] = sum of B[k-r+1..k]; recomputed exactly every 64 r values to bound rounding drift.
      wbuf.clear();
      std::uint64_t wk0 = 0;
      std::size_t ik = B.idx(k0), ikr = B.back(ik, r);
      const std::uint64_t every = 64 * r;
      std::uint64_t next_exact = (k0 + every - 1) / every * every;
      for (std::uint64_t k = k0; k < k1; ++k) {
        const double bk = B.data()[ik];
        const bool exact_now = k == next_exact;
        if (exact_now) next_exact += every;
        if (k + 1 < r) {
          lv.wrun += bk;
        } else {
          if (k + 1 == r || exact_now) {
            double w = 0.0;
            for (std::uint64_t q = k + 1 - r; q <= k; ++q) w += B.at(q);
            lv.wrun = w;
          } else {
            lv.wrun += bk - B.data()[ikr];
          }
          if (wbuf.empty()) wk0 = k;
          wbuf.push_back(lv.wrun);
        }
        ik = B.step(ik, 1);
        ikr = B.step(ikr, 1);
      }
      if (wbuf.empty()) continue;
      if (lv.w.empty()) lv.w.reset(wk0);
      lv.w.append(wbuf.data(), wbuf.size());  // at most one stride batch
      const std::uint64_t a = std::max<std::uint64_t>(wk0, 3 * r - 1);
      if (a < lv.w.end()) {
        lv.sum += ring_sum(lv.w, a, lv.w.end(), r, 2);
        lv.terms += lv.w.end() - a;
      }
    }
  }

  // Append values to stride si (P always; B for the modified kinds) and cascade to the next stride.
  void feed(std::size_t si, const double* pv, std::size_t pn, const double* bv, std::size_t bn) {
    Stride& st = strides[si];
    const std::uint64_t kp0 = st.p.end();
    const std::uint64_t kb0 = st.b.end();
    st.p.append(pv, pn);
    if (modified) st.b.append(bv, bn);
    after_append(si, kp0, kb0, bn);
  }

  // Process the values just appended to stride si and cascade to the next stride.
  void after_append(std::size_t si, std::uint64_t kp0, std::uint64_t kb0, std::size_t bn) {
    Stride& st = strides[si];
    const std::size_t pn = static_cast<std::size_t>(st.p.end() - kp0);
    // A far stride can get a P value without its B pair (or the reverse): a ring never appended to has
    // no buffer, so it must not be indexed (k % capacity 0 was a SIGFPE).
    if (pn > 0) process_p(si, kp0);
    if (modified && bn > 0) process_b(si, kb0);
    if (si + 1 >= strides.size()) return;
    std::vector<double> npv, nbv;  // next stride's batch (at most half of this one)
    npv.reserve(pn / 2 + 1);
    if (pn > 0) {
      std::uint64_t k = (kp0 + 1) / 2 * 2;
      for (std::size_t i = st.p.idx(std::min(k, st.p.end())); k < st.p.end(); k += 2, i = st.p.step(i, 2))
        npv.push_back(st.p.data()[i]);
    }
    if (modified && bn > 0) {
      nbv.reserve(bn / 2 + 1);
      std::size_t i = st.b.idx(kb0);
      for (std::uint64_t k = kb0; k < st.b.end(); ++k, i = st.b.step(i, 1)) {
        if (!st.half_b) { st.b_acc = st.b.data()[i]; st.half_b = true; }
        else { nbv.push_back(st.b_acc + st.b.data()[i]); st.half_b = false; }
      }
    }
    if (!npv.empty() || !nbv.empty()) feed(si + 1, npv.data(), npv.size(), nbv.data(), nbv.size());
  }

  void push_phase_block(std::span<const double> x) {
    for (std::size_t off = 0; off < x.size(); off += kMaxBatch) {
      const std::size_t n = std::min(kMaxBatch, x.size() - off);
      points += n;
      seg_points += n;
      feed(0, x.data() + off, n, x.data() + off, n);
    }
  }

  void reset_segment() {
    for (auto& st : strides) { st.p.reset(); st.b.reset(); st.half_b = false; st.b_acc = 0.0; }
    for (auto& lv : levels) {
      lv.w.reset();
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
  if (!im.have_ref) {
    // Bias reference: the mean of the first samples keeps the phase small (rounding) for any offset.
    const std::size_t n0 = std::min<std::size_t>(y.size(), 1024);
    double s = 0.0;
    for (std::size_t i = 0; i < n0; ++i) s += y[i];
    im.y_ref = s / static_cast<double>(n0);
    im.have_ref = true;
  }
  // Phase in units of y * tau0 (scaled at the end): x_{i+1} = x_i + (y_i - y_ref).
  std::size_t i = 0;
  while (i < y.size()) {
    const bool lead = !im.seg_started;
    if (lead) { im.x_last = 0.0; im.seg_started = true; }
    const std::size_t n = std::min(kChunk, y.size() - i);
    const double* src = y.data() + i;
    if (!im.modified) {
      // straight into the stride-0 ring: no intermediate copy
      Stride& st = im.strides[0];
      const std::uint64_t kp0 = st.p.end();
      const std::size_t total = n + (lead ? 1 : 0);
      st.p.append_with(total, [&](double* dst, std::size_t off, std::size_t run) {
        std::size_t o = off, w = 0;
        if (lead && o == 0) { dst[0] = 0.0; w = 1; }
        const std::size_t from = o == 0 ? 0 : o - (lead ? 1 : 0);
        im.x_last = detail::cumsum(src + from, run - w, im.y_ref, im.x_last, dst + w);
      });
      im.points += total;
      im.seg_points += total;
      im.after_append(0, kp0, 0, total);
    } else {
      auto& sc = im.scratch;
      sc.resize(kChunk + 1);
      std::size_t l = 0;
      if (lead) sc[l++] = 0.0;
      im.x_last = detail::cumsum(src, n, im.y_ref, im.x_last, sc.data() + l);
      im.push_phase_block(std::span<const double>(sc.data(), l + n));
    }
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
  for (const auto& st : impl_->strides) b += sizeof(Stride) + st.p.bytes() + st.b.bytes();
  for (const auto& lv : impl_->levels) b += sizeof(Level) + lv.w.bytes();
  b += (impl_->scratch.capacity() + impl_->sc[0].zext.capacity() + impl_->sc[1].zext.capacity() + impl_->wbuf.capacity()) *
       sizeof(double);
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
