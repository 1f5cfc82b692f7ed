// Allan deviation speed: the streaming estimator (octave taus) and the all-tau FFT path against the
// textbook baseline measured in the same run (one full pass over the phase per tau, as allantools
// does). Counters: stream_s / fast_cpu_s, textbook_s and ratio_vs_textbook = textbook_s / ours (wall time:
// the streaming estimator uses both cores), ratio_vs_textbook_1thread (wall) and
// ratio_vs_textbook_1thread_cpu (CPU seconds of the thread: holds on a loaded machine); the label names
// the CPU and the allan kernels' clone.
// Run: build/release/bin/memsnav_bench --benchmark_filter=Allan
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "memsnav/allan/allan.hpp"
#include "memsnav/sim/rng.hpp"
#include "baselines.hpp"

// Textbook: phase in memory, then for each tau one pass over all overlapping terms.
double memsnav::bench::textbook_octave(const std::vector<double>& y) {
  const auto x = memsnav::allan::rate_to_phase(y, 1.0);
  double acc = 0.0;
  using memsnav::allan::Kind;
  for (std::size_t m : memsnav::allan::octave_factors(Kind::oadev, x.size()))
    acc += *memsnav::allan::deviation_phase(x, 1.0, Kind::oadev, m);
  return acc;
}

namespace {
using memsnav::allan::Kind;
using Clock = std::chrono::steady_clock;

const std::vector<double>& rate_data(std::size_t n) {
  static std::vector<double> y;
  if (y.size() != n) {
    auto eng = memsnav::sim::make_engine(1, 0);
    std::normal_distribution<double> g(0.0, 1.0);
    y.resize(n);
    double b = 0.0;
    for (auto& v : y) {
      b += 1e-4 * g(eng);
      v = 0.3 + b + g(eng);
    }
  }
  return y;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using memsnav::bench::textbook_octave;

double stream_octave(const std::vector<double>& y, unsigned threads, std::size_t* state = nullptr) {
  memsnav::allan::StreamOptions o;
  o.kind = Kind::oadev;
  o.factors = memsnav::allan::octave_factors(Kind::oadev, y.size() + 1);
  o.threads = threads;
  memsnav::allan::StreamingAllan est(o);
  constexpr std::size_t kBlock = 1 << 16;
  for (std::size_t i = 0; i < y.size(); i += kBlock)
    est.push_rate(std::span<const double>(y.data() + i, std::min(kBlock, y.size() - i)));
  double acc = 0.0;
  for (const auto& p : est.results()) acc += p.dev;
  if (state) *state = est.state_bytes();
  return acc;
}

void BM_AllanOctave(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto& y = rate_data(n);
  double ts = 0, t1 = 0, tt = 0, c1 = 0, ct = 0;  // wall; c: CPU seconds of this thread
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    double c0 = memsnav::bench::thread_cpu_seconds();
    benchmark::DoNotOptimize(stream_octave(y, 1));
    c1 += memsnav::bench::thread_cpu_seconds() - c0;
    t1 += seconds_since(t0);
    t0 = Clock::now();
    benchmark::DoNotOptimize(stream_octave(y, 0, &bytes));
    const double s = seconds_since(t0);
    t0 = Clock::now();
    c0 = memsnav::bench::thread_cpu_seconds();
    benchmark::DoNotOptimize(textbook_octave(y));
    ct += memsnav::bench::thread_cpu_seconds() - c0;
    tt += seconds_since(t0);
    ts += s;
    state.SetIterationTime(s);
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["stream_s"] = ts / it;
  state.counters["stream_1thread_s"] = t1 / it;
  state.counters["textbook_s"] = tt / it;
  state.counters["ratio_vs_textbook"] = tt / ts;
  state.counters["ratio_vs_textbook_1thread"] = tt / t1;
  // Both single-threaded: their CPU-time ratio does not count time spent waiting for a core (a loaded
  // machine), which the wall-time ratios above do.
  state.counters["ratio_vs_textbook_1thread_cpu"] = ct / c1;
  state.counters["state_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["samples"] = static_cast<double>(n);
  state.SetLabel(memsnav::bench::machine_label_allan());
}
BENCHMARK(BM_AllanOctave)->Arg(1000000)->Arg(10000000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

// All taus: FFT/triangle path vs the textbook per-m pass (N^2), in CPU seconds of this thread. The textbook cost is measured on every
// 64th m and scaled by 64 (its cost per m is exactly L = N - 2m, so the scaling is faithful).
void BM_AllanAllTaus(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto& y = rate_data(n);
  const auto x = memsnav::allan::rate_to_phase(y, 1.0);
  double tf = 0, tt = 0;  // CPU seconds of this thread: both paths are single-threaded
  for (auto _ : state) {
    double t0 = memsnav::bench::thread_cpu_seconds();
    const auto all = memsnav::allan::oadev_all_taus(x, 1.0);
    benchmark::DoNotOptimize(all.data());
    const double f = memsnav::bench::thread_cpu_seconds() - t0;
    t0 = memsnav::bench::thread_cpu_seconds();
    double acc = 0.0;
    const std::size_t stride = n > 200000 ? 64 : 1;
    for (std::size_t m = 1; m <= all.size(); m += stride) acc += *memsnav::allan::deviation_phase(x, 1.0, Kind::oadev, m);
    benchmark::DoNotOptimize(acc);
    tt += (memsnav::bench::thread_cpu_seconds() - t0) * static_cast<double>(stride);
    tf += f;
    state.SetIterationTime(f);
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["fast_cpu_s"] = tf / it;
  state.counters["textbook_cpu_s"] = tt / it;
  state.counters["ratio_vs_textbook"] = tt / tf;
  state.SetLabel(memsnav::bench::machine_label_allan());
}
BENCHMARK(BM_AllanAllTaus)->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
