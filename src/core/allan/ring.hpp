#pragma once
// Storage of the streaming Allan estimator (streaming.cpp): the batch sizes of the hand-off, the
// circular buffers the power-of-two strides keep their lags in, and the block sums read from them.
// Internal to memsnav::core; header-only so the per-value paths inline as before.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "kernels.hpp"
#include "memsnav/allan/allan.hpp"

namespace memsnav::allan::detail {

constexpr std::size_t kChunk = 65536;         // phase points per internal batch (one thread hand-off)
constexpr std::size_t kMaxBatch = kChunk + 1;  // + the segment's leading x_0 = 0

// Uninitialised double array; large ones are 2 MiB aligned and their whole 2 MiB pages are marked for
// transparent huge pages, which removes most of the page-fault cost of first touching a 34 MB ring. The
// tail after the last whole huge page is not marked: a huge page there would make up to 2 MiB resident
// that the ring never uses (1.5 MB for the 2^21 ring: 33.3 MB of data in 17 huge pages).
struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<double[], FreeDeleter>;
inline Buffer make_buffer(std::size_t n) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes = std::max<std::size_t>(n, 1) * sizeof(double);
  void* p = nullptr;
  if (bytes >= kHuge) {
    p = std::aligned_alloc(kHuge, (bytes + kHuge - 1) / kHuge * kHuge);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (p) madvise(p, bytes / kHuge * kHuge, MADV_HUGEPAGE);
#endif
  } else {
    p = std::malloc(bytes);
  }
  if (!p) throw std::bad_alloc();
  return Buffer(static_cast<double*>(p));
}

// Circular store of consecutive values with segment-local indices k in [first(), end()). Holds at least
// the last `keep` values from before each append plus the appended batch; the buffer is reserved once and
// only the part a record writes becomes resident, so short records use little memory.
class Ring {
 public:
  void configure(std::size_t keep) { keep_ = std::max(keep_, keep); }
  /// Largest batch appended at once (stride s receives about kMaxBatch / s values per batch).
  void set_max_batch(std::size_t b) { max_batch_ = b; }
  std::size_t keep() const { return keep_; }
  std::uint64_t end() const { return end_; }
  std::uint64_t first() const { return end_ - std::min<std::uint64_t>(end_ - begin_, cap()); }
  bool empty() const { return end_ == begin_; }
  std::size_t cap() const { return cap_; }
  const double* data() const { return buf_.get(); }
  std::size_t idx(std::uint64_t k) const { return static_cast<std::size_t>(k % cap()); }
  double at(std::uint64_t k) const { return buf_[idx(k)]; }
  /// Bytes of the buffer that have been written (resident); the reservation is keep + one batch.
  std::size_t bytes() const { return static_cast<std::size_t>(used_) * sizeof(double); }
  /// Start a segment at index k (no value kept).
  void reset(std::uint64_t k = 0) { begin_ = end_ = k; }

  /// Appends n values written by fill(dst, run) in at most two contiguous runs.
  template <class Fill>
  void append_with(std::size_t n, Fill&& fill) {
    if (n == 0) return;
    if (n > max_batch_) throw std::logic_error("Ring: batch too large");
    // The full size is reserved at the first append (configure/set_max_batch come before any data):
    // pages that are never written are never resident, and a growing ring would need a copy (and, for
    // a moment, both buffers) each time it grew.
    if (!buf_) {
      cap_ = keep_ + max_batch_;
      buf_ = make_buffer(cap_);
    }
    std::size_t i = idx(end_);
    std::size_t done = 0;
    while (done < n) {
      const std::size_t run = std::min(n - done, cap() - i);
      fill(buf_.get() + i, done, run);
      done += run;
      i = 0;
    }
    end_ += n;
    used_ = std::max<std::uint64_t>(used_, std::min<std::uint64_t>(end_ - begin_, cap()));
  }
  void append(const double* v, std::size_t n) {
    append_with(n, [v](double* dst, std::size_t off, std::size_t run) { std::memcpy(dst, v + off, run * sizeof(double)); });
  }

  /// Walks indices of k, k - r, k - 2r, ... without a division per step.
  std::size_t step(std::size_t i, std::size_t r) const {
    i += r;
    return i >= cap() ? i - cap() : i;
  }
  std::size_t back(std::size_t i, std::uint64_t lag) const {
    const std::size_t l = static_cast<std::size_t>(lag % cap());
    return i >= l ? i - l : i + cap() - l;
  }

 private:
  Buffer buf_;
  std::size_t cap_ = 0;
  std::uint64_t used_ = 0;
  std::uint64_t begin_ = 0, end_ = 0;
  std::size_t keep_ = 1;
  std::size_t max_batch_ = kMaxBatch;
};

// sum over k in [k0, k1) of (x[k] - 2 x[k-r] + x[k-2r])^2 (lag count 2) or the third difference (3),
// over contiguous runs of the ring.
inline double ring_sum(const Ring& R, std::uint64_t k0, std::uint64_t k1, std::uint64_t r, int order) {
  if (k0 >= k1) return 0.0;
  const std::size_t cap = R.cap();
  const double* b = R.data();
  std::size_t i0 = R.idx(k0);
  std::size_t i1 = R.back(i0, r), i2 = R.back(i0, 2 * r), i3 = order == 3 ? R.back(i0, 3 * r) : 0;
  double s = 0.0;
  std::uint64_t k = k0;
  while (k < k1) {
    std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(k1 - k, cap - i0));
    n = std::min({n, cap - i1, cap - i2});
    if (order == 3) {
      n = std::min(n, cap - i3);
      s += sum_sq_d3(b + i0, b + i1, b + i2, b + i3, n);
    } else {
      s += sum_sq_d2(b + i0, b + i1, b + i2, n);
    }
    k += n;
    const auto adv = [&](std::size_t& i) { i += n; if (i == cap) i = 0; };
    adv(i0); adv(i1); adv(i2); if (order == 3) adv(i3);
  }
  return s;
}

// Adds a block of a series to its lag-1 sums (same result as Lag1Sums::add per value).
inline void lag_add_block(Lag1Sums& l, const double* z, std::size_t n) {
  if (n == 0) return;
  if (l.n > 0 && !l.cut) { l.s1 += l.last * z[0]; l.sl += l.last; l.sr += z[0]; ++l.pairs; }
  if (l.n == 0) l.first = z[0];
  l.cut = false;
  double s = 0.0;
  lag_sums(z, n, s, l.ss, l.s1);
  l.s += s;
  l.sl += s - z[n - 1];  // pairs inside the block: left members z[0..n-2], right members z[1..n-1]
  l.sr += s - z[0];
  l.pairs += n - 1;
  l.last = z[n - 1];
  l.n += n;
}

}  // namespace memsnav::allan::detail
