// Throughput and peak memory of the report's five-step pipeline (docs/pipeline.md). Every speed
// benchmark runs its job and a same-work baseline alternately in the same run (bench/baselines.hpp,
// PairTimer, CPU seconds of the benchmark thread) and prints ratio_vs_<baseline> (baseline time / ours,
// median over the pairs) beside both absolute rates; the label names the CPU and the code path.
//   build/release/bin/memsnav_bench --benchmark_filter=Pipeline --benchmark_min_time=0.2
// * Pipeline_InMemory/N: legacy::Integrator fed N samples from a 64 Ki ring in memory, against the
//   textbook loop (the report's five steps written out with local variables, same math, same input;
//   its final X, Y, G must equal the Integrator's bit for bit or the benchmark fails): ratio_vs_textbook.
// * Pipeline_ReadCompute/N: LegacyFolderReader + Integrator from the text files, no outputs, against the
//   naive program (read all four files into vectors with std::ifstream >>, then process()): ratio_vs_naive.
// * Pipeline_FullProcess/N: process_legacy_folder with the eight intermediate files (AtomicFile: fsync
//   and rename), against the naive program that also writes the eight files with std::ofstream <<
//   setprecision(17) (no fsync): ratio_vs_naive_full.
// * Pipeline_PeakMemory/...: the job run in a forked child; counter peak_rss_MiB = child's ru_maxrss minus
//   that of an idle child forked at the same point (so it is what the job itself added).
// Input folders are written once per N under $TMPDIR/memsnav_bench_pipeline/ by LegacyFolderWriter.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include "baselines.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/legacy/pipeline.hpp"

namespace {

namespace fs = std::filesystem;
using memsnav::legacy::Bias;
using memsnav::legacy::Params;

constexpr std::size_t kRing = 1 << 16;
constexpr std::int64_t kDt_ns = 165'000'000;  // the report's 0.165 s sampling (6.6)

// Deterministic plausible counts: accelerations and rates wandering around mid-scale (seeded LCG).
struct Ring {
  std::vector<double> ax, ay, g;
  Ring() : ax(kRing), ay(kRing), g(kRing) {
    std::uint64_t s = 20070425;
    auto next = [&s] {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>((s >> 33) % 41) - 20.0;
    };
    for (std::size_t i = 0; i < kRing; ++i) {
      ax[i] = 512.0 + next();
      ay[i] = 512.0 + next();
      g[i] = 512.0 + next();
    }
  }
};
const Ring& ring() {
  static const Ring r;
  return r;
}
const Bias kBias{512.0 * 5.0 / 1023.0, 512.0 * 5.0 / 1023.0, 512.0 * 5.0 / 1023.0};

fs::path bench_root() {
  const char* t = std::getenv("TMPDIR");
  return fs::path(t && *t ? t : "/tmp") / "memsnav_bench_pipeline";
}

// Legacy folder with n samples (written once, reused).
fs::path folder(std::size_t n) {
  const fs::path dir = bench_root() / ("n" + std::to_string(n));
  if (fs::exists(dir / "gyro.txt") && fs::exists(dir / "done")) return dir;
  const Ring& r = ring();
  memsnav::io::LegacyFolderWriter w(dir);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i & (kRing - 1);
    w.push(static_cast<std::int64_t>(i) * kDt_ns, static_cast<std::int64_t>(r.ax[k]),
           static_cast<std::int64_t>(r.ay[k]), static_cast<std::int64_t>(r.g[k]));
  }
  w.set_bias(kBias);
  w.close();
  std::ofstream(dir / "done") << n << "\n";
  return dir;
}

memsnav::legacy::Result in_memory(std::size_t n) {
  const Ring& r = ring();
  memsnav::legacy::Integrator in(Params{}, kBias);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i & (kRing - 1);
    in.push(static_cast<std::int64_t>(i) * kDt_ns, r.ax[k], r.ay[k], r.g[k]);
  }
  return in.result();
}

// The textbook loop: the report's five steps (5.2.1-5.2.5) written out once with local variables, the
// same formulas in the same order as legacy::Integrator (so the results are identical), no classes, no
// checks, no per-interval record.
memsnav::legacy::Result textbook(std::size_t n) {
  const Ring& r = ring();
  const Params p{};
  const double vpc = p.volts_per_count();
  double ax0 = 0, ay0 = 0, rate0 = 0, vx = 0, vy = 0, G = 0, X = 0, Y = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i & (kRing - 1);
    // Steps 3-4 for sample i: counts -> volts - bias -> m/s^2 and deg/s.
    double ax = (r.ax[k] * vpc - kBias.acc_x_V) / p.acc_x_sf_V_per_g * memsnav::units::kStandardGravity;
    double ay = (r.ay[k] * vpc - kBias.acc_y_V) / p.acc_y_sf_V_per_g * memsnav::units::kStandardGravity;
    if (std::fabs(ax) < p.threshold_mps2) ax = 0.0;
    if (std::fabs(ay) < p.threshold_mps2) ay = 0.0;
    const double rate = (r.g[k] * vpc - kBias.gyro_V) / p.gyro_sf_V_per_dps;
    if (i > 0) {  // interval i-1 with the values of sample i-1
      const double dt = memsnav::dt_seconds(static_cast<std::int64_t>(i - 1) * kDt_ns, static_cast<std::int64_t>(i) * kDt_ns);
      const double dx = vx * dt + 0.5 * ax0 * dt * dt;
      const double dy = vy * dt + 0.5 * ay0 * dt * dt;
      vx += ax0 * dt;
      vy += ay0 * dt;
      G += rate0 * dt;
      // Step 5: turn the displacement by the accumulated rotation.
      const double phi = std::atan2(dy, dx) + memsnav::units::deg_to_rad(G);
      const double P = std::sqrt(dx * dx + dy * dy);
      X += P * std::cos(phi);
      Y += P * std::sin(phi);
    }
    ax0 = ax;
    ay0 = ay;
    rate0 = rate;
  }
  return memsnav::legacy::Result{X, Y, G, n};
}

memsnav::legacy::Result read_compute(const fs::path& dir) {
  memsnav::io::LegacyFolderReader rd(dir);
  memsnav::legacy::Integrator in(Params{}, memsnav::io::read_cal_file(dir / "cal.txt"));
  memsnav::io::LegacySample s;
  while (rd.next(s))
    in.push(s.t_ns, static_cast<double>(s.acc_x_counts), static_cast<double>(s.acc_y_counts),
            static_cast<double>(s.gyro_counts));
  return in.result();
}

memsnav::legacy::Result full_process(const fs::path& dir) {
  memsnav::io::LegacyProcessOptions o;
  return memsnav::io::process_legacy_folder(dir, bench_root() / "out", o);
}

// The obvious implementation: slurp every file into vectors with iostreams, then compute.
struct NaiveInput {
  std::vector<std::int64_t> t;
  std::vector<double> ax, ay, g;
  Bias b;
};
NaiveInput naive_read(const fs::path& dir) {
  NaiveInput in;
  {
    std::ifstream f(dir / "timing.txt");
    double v;
    while (f >> v) in.t.push_back(static_cast<std::int64_t>(v * 1e9 + 0.5));
  }
  auto slurp = [&dir](const char* name, std::vector<double>& out) {
    std::ifstream f(dir / name);
    double v;
    while (f >> v) out.push_back(v);
  };
  slurp("accelx.txt", in.ax);
  slurp("accely.txt", in.ay);
  slurp("gyro.txt", in.g);
  std::ifstream c(dir / "cal.txt");
  c >> in.b.acc_x_V >> in.b.acc_y_V >> in.b.gyro_V;
  return in;
}

memsnav::legacy::Result naive(const fs::path& dir) {
  const NaiveInput in = naive_read(dir);
  return memsnav::legacy::process(Params{}, in.b, in.t, in.ax, in.ay, in.g);
}

// The obvious implementation of the whole job: the naive read, then the report's values sample by sample
// written to the eight files with std::ofstream << at 17 significant digits (round-trip; no fsync).
memsnav::legacy::Result naive_full(const fs::path& dir) {
  const NaiveInput d = naive_read(dir);
  const fs::path out_dir = bench_root() / "out_naive";
  fs::create_directories(out_dir);
  std::vector<std::ofstream> out;
  for (const char* name : memsnav::io::legacy_files::kOutputs) {
    out.emplace_back(out_dir / name);
    out.back() << std::setprecision(17);
  }
  memsnav::legacy::Integrator in(Params{}, d.b);
  for (std::size_t i = 0; i < d.t.size(); ++i) {
    const bool interval = in.push(d.t[i], d.ax[i], d.ay[i], d.g[i]);
    const auto& sv = in.last_sample();
    out[0] << sv.acc_x_cal_V << '\n';
    out[1] << sv.acc_y_cal_V << '\n';
    out[2] << sv.gyro_cal_V << '\n';
    if (interval) {
      const auto& iv = in.last_interval();
      out[3] << iv.dx_m << '\n';
      out[4] << iv.dy_m << '\n';
      out[5] << iv.G_deg << '\n';
      out[6] << iv.X_m << '\n';
      out[7] << iv.Y_m << '\n';
    }
  }
  return in.result();
}

// Runs job and baseline alternately for every benchmark iteration and prints both rates and the ratio.
template <class Job, class Base>
void paired(benchmark::State& st, std::size_t n, const char* baseline, Job job, Base base) {
  memsnav::bench::PairTimer t;
  for (auto _ : st)
    st.SetIterationTime(t.run([&] { benchmark::DoNotOptimize(job()); }, [&] { benchmark::DoNotOptimize(base()); }));
  memsnav::bench::set_pair_counters(st, t, static_cast<double>(n), "samples_per_s", baseline);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(n));
  st.SetLabel(memsnav::bench::machine_label());
}

void Pipeline_InMemory(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const auto a = in_memory(n), b = textbook(n);
  if (a.x_m != b.x_m || a.y_m != b.y_m || a.heading_deg != b.heading_deg) {
    st.SkipWithError("the textbook loop does not reproduce the Integrator: not the same work");
    return;
  }
  paired(st, n, "textbook", [n] { return in_memory(n); }, [n] { return textbook(n); });
}
BENCHMARK(Pipeline_InMemory)->Arg(100000)->Arg(1000000)->Arg(10000000)->UseManualTime()->Unit(benchmark::kMillisecond);

void Pipeline_ReadCompute(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const fs::path dir = folder(n);
  paired(st, n, "naive", [&dir] { return read_compute(dir); }, [&dir] { return naive(dir); });
}
BENCHMARK(Pipeline_ReadCompute)->Arg(100000)->Arg(1000000)->Arg(10000000)->UseManualTime()->Unit(benchmark::kMillisecond);

void Pipeline_FullProcess(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const fs::path dir = folder(n);
  paired(st, n, "naive_full", [&dir] { return full_process(dir); }, [&dir] { return naive_full(dir); });
}
BENCHMARK(Pipeline_FullProcess)->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond);

// ru_maxrss (KiB) of a forked child running job(); -1 on failure.
template <class F>
long child_maxrss_kib(F job) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    job();
    ::_exit(0);
  }
  if (pid < 0) return -1;
  int status = 0;
  struct rusage ru {};
  if (::wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return ru.ru_maxrss;
}

// mode 0: in memory, 1: read+compute, 2: full process, 3: naive baseline.
void Pipeline_PeakMemory(benchmark::State& st) {
  const auto mode = st.range(0);
  const auto n = static_cast<std::size_t>(st.range(1));
  const fs::path dir = mode == 0 ? fs::path() : folder(n);
  ring();
  double delta_kib = 0.0;
  for (auto _ : st) {
    const long idle = child_maxrss_kib([] {});
    const long used = child_maxrss_kib([&] {
      if (mode == 0) benchmark::DoNotOptimize(in_memory(n));
      if (mode == 1) benchmark::DoNotOptimize(read_compute(dir));
      if (mode == 2) benchmark::DoNotOptimize(full_process(dir));
      if (mode == 3) benchmark::DoNotOptimize(naive(dir));
    });
    if (idle < 0 || used < 0) {
      st.SkipWithError("child failed");
      return;
    }
    delta_kib = static_cast<double>(used - idle);
  }
  st.counters["peak_rss_MiB"] = delta_kib / 1024.0;
  st.SetLabel(std::string(mode == 0 ? "in_memory" : mode == 1 ? "read_compute" : mode == 2 ? "full_process" : "naive") +
              "; " + memsnav::bench::machine_label());
}
BENCHMARK(Pipeline_PeakMemory)
    ->ArgsProduct({{0, 1}, {100000, 1000000, 10000000}})
    ->Args({2, 100000})
    ->Args({2, 1000000})
    ->Args({3, 100000})
    ->Args({3, 1000000})
    ->Args({3, 10000000})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
