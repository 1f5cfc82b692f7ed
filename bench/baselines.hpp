#pragma once
// What every benchmark shares: the machine label it prints (CPU model, the instruction set the code was
// compiled for, the clone GCC's target_clones picks for the allan kernels), a timer that runs a job and
// its baseline alternately in the same run, and baselines used by several benchmarks (one definition
// each, in the file named). Speed figures are quoted as ratio_vs_<baseline> counters: absolute rates
// move with the machine and its load, ratios of interleaved runs much less.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

namespace memsnav::bench {

/// "model name" of /proc/cpuinfo ("unknown CPU" when absent).
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

/// The instruction set this code was compiled for (all of memsnav but the allan kernels), from the
/// compiler's macros.
inline std::string compiled_isa() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__)
  return "AVX2";
#elif defined(__x86_64__)
  return "x86-64 baseline (SSE2)";
#else
  return "non-x86";
#endif
}

/// The clone GCC's target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default") picks on this CPU for
/// the allan kernels (src/core/allan/kernels.cpp).
inline std::string simd_path() {
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4 (AVX-512)";
  if (__builtin_cpu_supports("x86-64-v3")) return "x86-64-v3 (AVX2)";
#endif
  return "default clone";
}

/// Label of a benchmark whose hot code has no runtime-dispatched kernels.
inline std::string machine_label() { return cpu_model() + "; code: " + compiled_isa() + ", no SIMD kernels"; }
/// Label of a benchmark that runs the allan kernels.
inline std::string machine_label_allan() {
  return cpu_model() + "; code: " + compiled_isa() + "; allan kernels: " + simd_path();
}

/// CPU seconds of the calling thread (user + system): under load this is the figure that does not
/// include time spent waiting for a core.
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
inline double wall_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Runs a job and its baseline alternately (the order swaps every call, so neither always gets the warm
/// cache), timing each with `clock` (thread CPU for single-threaded work, wall for threaded work).
class PairTimer {
 public:
  using ClockFn = double (*)();
  explicit PairTimer(ClockFn clock = thread_cpu_seconds) : clock_(clock) {}

  /// One pair; returns the job's seconds (for State::SetIterationTime).
  template <class Job, class Base>
  double run(Job&& job, Base&& base) {
    double tj = 0.0, tb = 0.0;
    const auto time = [this](auto&& f) {
      const double t0 = clock_();
      f();
      return clock_() - t0;
    };
    if (ours_.size() % 2 == 0) {
      tj = time(job);
      tb = time(base);
    } else {
      tb = time(base);
      tj = time(job);
    }
    ours_.push_back(tj);
    base_.push_back(tb);
    return tj;
  }
  double job_seconds() const { return sum(ours_); }
  double baseline_seconds() const { return sum(base_); }
  /// Median over the pairs of baseline time / job time (> 1: the job is faster).
  double ratio() const {
    std::vector<double> r;
    for (std::size_t i = 0; i < ours_.size(); ++i) r.push_back(base_[i] / ours_[i]);
    if (r.empty()) return 0.0;
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    return r[r.size() / 2];
  }
  std::size_t pairs() const { return ours_.size(); }

 private:
  static double sum(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s;
  }
  ClockFn clock_;
  std::vector<double> ours_, base_;
};

/// Sets `<name>` (items per second of the job), `baseline_<name>` and `ratio_vs_<baseline>` from a
/// PairTimer, `items` per pair.
inline void set_pair_counters(benchmark::State& st, const PairTimer& t, double items, const std::string& name,
                              const std::string& baseline) {
  const double n = items * static_cast<double>(t.pairs());
  st.counters[name] = n / t.job_seconds();
  st.counters[baseline + "_" + name] = n / t.baseline_seconds();
  st.counters["ratio_vs_" + baseline] = t.ratio();
}

/// Textbook OADEV at octave taus (bench_allan.cpp): phase in memory, then one full pass over all
/// overlapping terms per tau, as allantools does. Input: rate samples at tau0 = 1 s. Returns the sum of
/// the deviations (to keep the work observable).
double textbook_octave(const std::vector<double>& y);

}  // namespace memsnav::bench
