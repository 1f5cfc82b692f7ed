// Run-store throughput (issue 10): sustained recording of 6 counts channels at 10 kHz into a run
// (RunStoreWriter, default options: commit every 100 ms of data, WAL, synchronous=FULL), against
// baselines written in the same run, interleaved (PairTimer, wall clock: the fsyncs are the cost):
//   BM_RunStoreVsCsvSink   the project's CSV sink (text, one fsync at close)
//   BM_RunStoreVsRawFsync  raw fwrite of the binary frames with fflush + fdatasync every 100 ms of data
//                          (the same durability promise, no database)
// Counters: samples_per_s, ratio_vs_<baseline> (> 1: the run store is faster), realtime_x (samples/s
// over 10 kHz), bytes_per_sample of each output. BM_RunStorePeakRss/S writes S seconds of data in a
// child process and reports its peak RSS (bounded: the same for 60 s and 600 s of data).
// Run: cmake --build build/release --target memsnav_bench
//      build/release/bin/memsnav_bench --benchmark_filter=RunStore
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "baselines.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sink.hpp"

namespace {
namespace fs = std::filesystem;
using memsnav::Frame;

constexpr std::int64_t kDtNs = 100'000;  // 10 kHz
constexpr std::uint64_t kFramesPerPair = 100'000;  // 10 s of data

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("memsnav_bench_" + std::to_string(::getuid()) + "_" + name);
}
void remove_run(const fs::path& p) {
  for (const char* s : {"", "-wal", "-shm", "-journal"}) fs::remove(p.string() + s);
}

memsnav::Layout layout() {
  memsnav::Layout l;
  for (const char* n : {"acc_x_counts", "acc_y_counts", "acc_z_counts", "gyro_x_counts", "gyro_y_counts", "gyro_z_counts"})
    l.channels.push_back({n, memsnav::Unit::counts});
  return l;
}

// A 10-bit ADC near mid-scale with a few counts of noise (a cheap LCG: the frames are made on the fly,
// so that the peak RSS is the writer's, not a frame buffer's).
struct FrameMaker {
  std::uint64_t state = 2007;
  Frame next(std::uint64_t i) {
    Frame f;
    f.t_ns = static_cast<std::int64_t>(i) * kDtNs;
    f.seq = i;
    for (std::size_t c = 0; c < 6; ++c) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      f.value[c] = static_cast<double>(500 + c * 3 + ((state >> 33) % 9));
    }
    return f;
  }
};

memsnav::RecordingInfo info() {
  memsnav::RecordingInfo r;
  r.profile = "testbed-2007";
  r.rate_hz = 10000.0;
  r.device = "bench";
  return r;
}

void write_sink(memsnav::io::RecordingSink& sink, std::uint64_t frames) {
  FrameMaker m;
  sink.open(layout(), info());
  for (std::uint64_t i = 0; i < frames; ++i) sink.write(m.next(i));
  sink.close();
}

double write_run(const fs::path& p, std::uint64_t frames) {
  remove_run(p);
  memsnav::io::RunStoreOptions o;
  o.adc_bits = 10;
  memsnav::io::RunStoreWriter w(p, o);
  write_sink(w, frames);
  return static_cast<double>(fs::file_size(p)) / static_cast<double>(frames);
}

double write_csv(const fs::path& p, std::uint64_t frames) {
  fs::remove(p);
  auto sink = memsnav::io::make_sink("csv:" + p.string(), memsnav::io::SinkOptions{10});
  write_sink(*sink, frames);
  return static_cast<double>(fs::file_size(p)) / static_cast<double>(frames);
}

// t_ns, seq, saturated and the 6 values as they are in memory; fdatasync every 100 ms of data.
double write_raw(const fs::path& p, std::uint64_t frames) {
  FrameMaker m;
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + p.string());
  for (std::uint64_t i = 0; i < frames; ++i) {
    const Frame fr = m.next(i);
    std::fwrite(&fr.t_ns, sizeof fr.t_ns, 1, f);
    std::fwrite(&fr.seq, sizeof fr.seq, 1, f);
    std::fwrite(&fr.saturated, sizeof fr.saturated, 1, f);
    std::fwrite(fr.value.data(), sizeof(double), 6, f);
    if ((i + 1) % 1000 == 0) {
      std::fflush(f);
      ::fdatasync(::fileno(f));
    }
  }
  std::fflush(f);
  ::fdatasync(::fileno(f));
  std::fclose(f);
  return static_cast<double>(fs::file_size(p)) / static_cast<double>(frames);
}

template <class Base>
void pair_bench(benchmark::State& state, Base&& base, const std::string& base_name, const fs::path& base_path) {
  const fs::path run = scratch("run_store.db");
  memsnav::bench::PairTimer t(memsnav::bench::wall_seconds);
  double run_bytes = 0.0, base_bytes = 0.0;
  for (auto _ : state) {
    const double s = t.run([&] { run_bytes = write_run(run, kFramesPerPair); },
                           [&] { base_bytes = base(base_path, kFramesPerPair); });
    state.SetIterationTime(s);
  }
  memsnav::bench::set_pair_counters(state, t, static_cast<double>(kFramesPerPair), "samples_per_s", base_name);
  state.counters["realtime_x"] = state.counters["samples_per_s"] / 10000.0;
  state.counters["bytes_per_sample"] = run_bytes;
  state.counters[base_name + "_bytes_per_sample"] = base_bytes;
  state.SetLabel("6 counts channels, 10 kHz, 100 ms transactions; " + memsnav::bench::machine_label() + "; " +
                 fs::temp_directory_path().string());
  remove_run(run);
  fs::remove(base_path);
}

void BM_RunStoreVsCsvSink(benchmark::State& state) { pair_bench(state, write_csv, "csv_sink", scratch("run_store.csv")); }
BENCHMARK(BM_RunStoreVsCsvSink)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_RunStoreVsRawFsync(benchmark::State& state) {
  pair_bench(state, write_raw, "raw_fsync", scratch("run_store.bin"));
}
BENCHMARK(BM_RunStoreVsRawFsync)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

// Peak RSS of a child that writes `seconds` of data (ru_maxrss of the child alone, KiB on Linux).
void BM_RunStorePeakRss(benchmark::State& state) {
  const auto frames = static_cast<std::uint64_t>(state.range(0)) * 10'000;
  const fs::path run = scratch("run_store_rss.db");
  double rss_mb = 0.0, wall = 0.0;
  for (auto _ : state) {
    remove_run(run);
    const double t0 = memsnav::bench::wall_seconds();
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        (void)write_run(run, frames);
      } catch (...) {
        _exit(1);
      }
      _exit(0);
    }
    int status = 0;
    rusage ru{};
    ::wait4(pid, &status, 0, &ru);
    wall = memsnav::bench::wall_seconds() - t0;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError("child failed");
    rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
    state.SetIterationTime(wall);
  }
  state.counters["peak_rss_MB"] = rss_mb;
  state.counters["samples_per_s"] = static_cast<double>(frames) / wall;
  state.SetLabel(std::to_string(state.range(0)) + " s of data; " + memsnav::bench::machine_label());
  remove_run(run);
}
BENCHMARK(BM_RunStorePeakRss)->Arg(60)->Arg(600)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
