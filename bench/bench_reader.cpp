// Text reading speed. (1) TableReader (fast_float over 1 MiB blocks; xz decompressed on a thread of its
// own) against the old-style reader measured in the same run (std::getline + std::strtod per field; for
// xz: decompression in the reading thread, then the same), as MB of text per second and per core, and
// ratio_vs_getline_strtod = baseline wall time / ours (and _cpu: process CPU seconds). The labels name the CPU and the code path
// (bench/baselines.hpp).
// (2) The whole `memsnav allan FILE --rate 100` process on a 1e7-line one-column file against numpy's
// read of the same file plus the textbook (C++ or numpy) one-pass-per-tau OADEV at octave taus (issue 8),
// in wall time and in CPU seconds (ratio_cpu_vs_*: holds on a loaded machine), with the load average.
// Run: cmake --build build/release --target memsnav_cli memsnav_bench
//      build/release/bin/memsnav_bench --benchmark_filter='Read|Whole'
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <lzma.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "baselines.hpp"
#include "memsnav/io/table_reader.hpp"

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("memsnav_bench_" + std::to_string(::getuid()) + "_" + name);
}
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Text like a logged IMU: a time column (multi-column files) and 9 significant digits of noise.
void write_table(const fs::path& p, std::size_t rows, std::size_t cols) {
  std::mt19937_64 eng(7);
  std::normal_distribution<double> g(0.0, 0.01);
  std::ofstream out(p, std::ios::binary);
  std::string s;
  if (cols > 1) {
    s = "t_s";
    for (std::size_t c = 1; c < cols; ++c) s += ",ch" + std::to_string(c);
    s += '\n';
  }
  char buf[64];
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < cols; ++c) {
      if (c > 0) s += ',';
      const double v = (c == 0 && cols > 1) ? 0.01 * static_cast<double>(i) : 0.3 + g(eng);
      s.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9).ptr);
    }
    s += '\n';
    if (s.size() > (1U << 20)) {
      out << s;
      s.clear();
    }
  }
  out << s;
}

std::string slurp(const fs::path& p) {
  std::string s(fs::file_size(p), '\0');
  std::ifstream(p, std::ios::binary).read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

void write_xz(const fs::path& src, const fs::path& dst) {
  const std::string text = slurp(src);
  std::string z(lzma_stream_buffer_bound(text.size()), '\0');
  std::size_t pos = 0;
  (void)lzma_easy_buffer_encode(1, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const std::uint8_t*>(text.data()),
                          text.size(), reinterpret_cast<std::uint8_t*>(z.data()), &pos, z.size());
  std::ofstream(dst, std::ios::binary).write(z.data(), static_cast<std::streamsize>(pos));
}

struct Input {
  fs::path path;
  double text_mb;  // decompressed text size
};

const Input& input(int kind) {  // 0 plain one-column, 1 plain 7-column CSV, 2 xz one-column
  static Input in[3];
  if (in[kind].path.empty()) {
    const fs::path one = scratch("one.txt"), seven = scratch("seven.csv"), xz = scratch("one.txt.xz");
    if (kind != 1 && !fs::exists(one)) write_table(one, 4000000, 1);
    if (kind == 1 && !fs::exists(seven)) write_table(seven, 1000000, 7);
    if (kind == 2 && !fs::exists(xz)) write_xz(one, xz);
    in[kind].path = kind == 0 ? one : kind == 1 ? seven : xz;
    in[kind].text_mb = static_cast<double>(fs::file_size(kind == 1 ? seven : one)) / 1e6;
  }
  return in[kind];
}

double read_rows(const fs::path& p) {  // the per-row API today's commands use
  memsnav::io::TableReader r(p);
  std::vector<double> row;
  double acc = 0;
  while (r.next(row)) acc += row.back();
  return acc;
}

double read_batches(const fs::path& p) {
  memsnav::io::TableReader r(p);
  constexpr std::size_t kRows = 4096;
  std::vector<double> block(kRows * r.columns().size());
  double acc = 0;
  while (const std::size_t n = r.next_rows(block.data(), kRows)) acc += block[n - 1];
  return acc;
}

// Old-style baseline: line by line into a std::string, fields with strtod.
double parse_getline_strtod(std::istream& in) {
  std::string line;
  double acc = 0;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && !line.empty() && line[0] == 't') {  // header
      first = false;
      continue;
    }
    first = false;
    const char* s = line.c_str();
    char* e = nullptr;
    for (;;) {
      acc += std::strtod(s, &e);
      if (*e != ',') break;
      s = e + 1;
    }
  }
  return acc;
}

double read_baseline(const fs::path& p) {
  if (p.extension() != ".xz") {
    std::ifstream in(p);
    return parse_getline_strtod(in);
  }
  // Decompress in the reading thread (no overlap), then parse.
  const std::string z = slurp(p);
  std::string text;
  lzma_stream s = LZMA_STREAM_INIT;
  if (lzma_stream_decoder(&s, UINT64_MAX, 0) != LZMA_OK) return 0.0;
  s.next_in = reinterpret_cast<const std::uint8_t*>(z.data());
  s.avail_in = z.size();
  std::vector<char> out(1 << 20);
  lzma_ret r = LZMA_OK;
  while (r == LZMA_OK) {
    s.next_out = reinterpret_cast<std::uint8_t*>(out.data());
    s.avail_out = out.size();
    r = lzma_code(&s, LZMA_FINISH);
    text.append(out.data(), out.size() - s.avail_out);
  }
  lzma_end(&s);
  std::istringstream in(std::move(text));
  return parse_getline_strtod(in);
}

void BM_ReadText(benchmark::State& state) {
  const Input& in = input(static_cast<int>(state.range(0)));
  double wall = 0, cpu = 0, wall_batch = 0, base = 0, base_cpu = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    double c0 = cpu_seconds();
    benchmark::DoNotOptimize(read_rows(in.path));
    const double w = seconds_since(t0);
    cpu += cpu_seconds() - c0;
    t0 = Clock::now();
    benchmark::DoNotOptimize(read_batches(in.path));
    wall_batch += seconds_since(t0);
    t0 = Clock::now();
    c0 = cpu_seconds();
    benchmark::DoNotOptimize(read_baseline(in.path));
    base_cpu += cpu_seconds() - c0;
    base += seconds_since(t0);
    wall += w;
    state.SetIterationTime(w);
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["text_MB"] = in.text_mb;
  state.counters["MB_per_s"] = in.text_mb * it / wall;
  state.counters["MB_per_s_per_core"] = in.text_mb * it / cpu;
  state.counters["MB_per_s_batch"] = in.text_mb * it / wall_batch;
  state.counters["baseline_MB_per_s"] = in.text_mb * it / base;
  state.counters["ratio_vs_getline_strtod"] = base / wall;
  // CPU seconds of the process (all threads): not counting time spent waiting for a core, so it holds
  // on a loaded machine; it leaves out the gain of overlapping xz decoding with parsing, which only the
  // wall-time ratio shows.
  state.counters["ratio_vs_getline_strtod_cpu"] = base_cpu / cpu;
  static const char* kNames[] = {"plain 1 column", "plain 7-column CSV", "xz 1 column"};
  state.SetLabel(std::string(kNames[state.range(0)]) + "; " + memsnav::bench::machine_label());
}
BENCHMARK(BM_ReadText)->DenseRange(0, 2)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

struct ChildRun {
  double wall_s;
  double cpu_s;       // user + system
  double max_rss_mb;  // an upper bound: includes what this process had resident when it forked
  int status;
};

double resident_mb() {  // of this process, now
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1048576.0;
}

// fork + exec, not posix_spawn: a vfork-style child shares this process's memory until exec and the
// kernel then charges this process's peak to the child's ru_maxrss; after fork it is charged only what
// is resident now (a few MB, printed as parent_rss_MB).
ChildRun run_quiet(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ChildRun r{0, 0, 0, -1};
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) return r;
  rusage ru{};
  wait4(pid, &r.status, 0, &ru);
  r.wall_s = seconds_since(t0);
  const auto secs = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  r.cpu_s = secs(ru.ru_utime) + secs(ru.ru_stime);
  r.max_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
  return r;
}

// numpy's two readers of a one-column text file, and a numpy one-pass-per-tau OADEV at octave taus
// (phase by cumulative sum, then one vectorised pass over the record per tau: the usual numpy way),
// timed inside Python (interpreter start-up and the numpy import are not counted, which favours the
// baseline), in wall seconds and in CPU seconds of the process (time.process_time: holds on a loaded
// machine). Prints "fromfile_s loadtxt_s oadev_s fromfile_cpu_s loadtxt_cpu_s oadev_cpu_s n n".
constexpr const char* kNumpyScript = R"(import sys, time
import numpy as np
p = sys.argv[1]
rate = 100.0
best = cbest = 1e9
for _ in range(3):
    t = time.perf_counter(); c = time.process_time(); a = np.fromfile(p, sep='\n')
    best = min(best, time.perf_counter() - t); cbest = min(cbest, time.process_time() - c)
t = time.perf_counter(); c = time.process_time(); b = np.loadtxt(p)
lt = time.perf_counter() - t; lc = time.process_time() - c
t = time.perf_counter(); c = time.process_time()
x = np.concatenate(([0.0], np.cumsum(a))) / rate
m = 1
out = []
while 2 * m < x.size:
    d = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
    tau = m / rate
    out.append(np.sqrt(np.mean(d * d) / (2.0 * tau * tau)))
    m *= 2
ov = time.perf_counter() - t; oc = time.process_time() - c
print(best, lt, ov, cbest, lc, oc, a.size, b.size)
)";

double load_average() {  // 1-minute load average of the machine, when the run starts
  std::ifstream in("/proc/loadavg");
  double l = -1.0;
  in >> l;
  return l;
}

void BM_AllanWholeCommand(benchmark::State& state) {
  const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path() / "memsnav";
  if (!fs::exists(exe)) {
    state.SkipWithError("build the memsnav_cli target first");
    return;
  }
  constexpr std::size_t kLines = 10000000;
  const fs::path file = scratch("allan_1e7.txt");
  if (!fs::exists(file)) write_table(file, kLines, 1);
  const fs::path script = scratch("numpy_read.py");
  std::ofstream(script) << kNumpyScript;

  double best_wall = 1e9, cpu = 0, best_cpu = 1e9, rss = 0, np_fromfile = 0, np_loadtxt = 0, np_oadev = 0;
  double np_fromfile_cpu = 0, np_loadtxt_cpu = 0, np_oadev_cpu = 0, textbook = 1e9, textbook_cpu = 1e9;
  double start_cpu = 1e9, start_rss = 0;
  const double parent_rss = resident_mb();
  const double load = load_average();
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k) {  // best of 3: the machine is shared
      const ChildRun run = run_quiet({exe.string(), "allan", file.string(), "--rate", "100"});
      if (!WIFEXITED(run.status) || WEXITSTATUS(run.status) != 0) {
        state.SkipWithError("memsnav allan failed");
        return;
      }
      if (run.wall_s < best_wall) cpu = run.cpu_s;
      best_wall = std::min(best_wall, run.wall_s);
      best_cpu = std::min(best_cpu, run.cpu_s);
      rss = std::max(rss, run.max_rss_mb);
    }
    // Process start alone (the dynamic loader mapping and relocating the libraries, static
    // initialisers, the command line): the floor under any command's time and resident memory.
    for (int k = 0; k < 3; ++k) {
      const ChildRun run = run_quiet({exe.string(), "--version"});
      start_cpu = std::min(start_cpu, run.cpu_s);
      start_rss = std::max(start_rss, run.max_rss_mb);
    }
    const std::string cmd = "/usr/bin/python3 " + script.string() + " " + file.string();
    FILE* py = popen(cmd.c_str(), "r");
    double n1 = 0, n2 = 0;
    if (!py ||
        std::fscanf(py, "%lf %lf %lf %lf %lf %lf %lf %lf", &np_fromfile, &np_loadtxt, &np_oadev, &np_fromfile_cpu,
                    &np_loadtxt_cpu, &np_oadev_cpu, &n1, &n2) != 8 ||
        n1 != static_cast<double>(kLines)) {
      if (py) pclose(py);
      state.SkipWithError("numpy baseline failed (is python3-numpy installed?)");
      return;
    }
    pclose(py);
    // Samples for the textbook estimator, read after the child runs (so they are not charged to them)
    // and not timed: the baseline's read is numpy's.
    std::vector<double> y;
    y.reserve(kLines);
    {
      memsnav::io::TableReader r(file);
      std::vector<double> row;
      while (r.next(row)) y.push_back(row[0]);
    }
    for (int k = 0; k < 3; ++k) {
      const auto t0 = Clock::now();
      const double c0 = memsnav::bench::thread_cpu_seconds();
      benchmark::DoNotOptimize(memsnav::bench::textbook_octave(y));
      textbook_cpu = std::min(textbook_cpu, memsnav::bench::thread_cpu_seconds() - c0);
      textbook = std::min(textbook, seconds_since(t0));
    }
    state.SetIterationTime(best_wall);
  }
  const double np_read = std::min(np_fromfile, np_loadtxt);
  const double np_read_cpu = std::min(np_fromfile_cpu, np_loadtxt_cpu);
  state.counters["memsnav_s"] = best_wall;
  state.counters["memsnav_cpu_s"] = cpu;
  state.counters["memsnav_best_cpu_s"] = best_cpu;
  state.counters["memsnav_maxrss_MB"] = rss;  // MiB (ru_maxrss / 1024), the peak of the 3 runs
  state.counters["memsnav_start_maxrss_MB"] = start_rss;  // `memsnav --version`: libraries + program
  state.counters["memsnav_start_cpu_s"] = start_cpu;
  state.counters["parent_rss_MB"] = parent_rss;
  state.counters["load_1min"] = load;
  state.counters["numpy_fromfile_s"] = np_fromfile;
  state.counters["numpy_loadtxt_s"] = np_loadtxt;
  state.counters["numpy_read_cpu_s"] = np_read_cpu;
  state.counters["textbook_oadev_s"] = textbook;
  state.counters["textbook_oadev_cpu_s"] = textbook_cpu;
  state.counters["numpy_oadev_s"] = np_oadev;
  state.counters["numpy_oadev_cpu_s"] = np_oadev_cpu;
  // Two baselines, both measured in this run: numpy read + C++ textbook OADEV (the stricter), and
  // numpy read + numpy one-pass-per-tau OADEV (an all-numpy workflow); in wall time (best of each) and
  // in CPU seconds (the baselines are single-threaded; memsnav's CPU is that of all its threads, so the
  // CPU ratio does not credit it for using two cores, and holds when the machine is loaded).
  state.counters["ratio_vs_numpy_read_cpp_oadev"] = (np_read + textbook) / best_wall;
  state.counters["ratio_vs_numpy_read_numpy_oadev"] = (np_read + np_oadev) / best_wall;
  state.counters["ratio_cpu_vs_numpy_read_cpp_oadev"] = (np_read_cpu + textbook_cpu) / best_cpu;
  state.counters["ratio_cpu_vs_numpy_read_numpy_oadev"] = (np_read_cpu + np_oadev_cpu) / best_cpu;
  state.SetLabel(memsnav::bench::machine_label_allan() + "; reader: plain-decimal fast path + fast_float, " +
                 "read thread ahead of the estimator; baseline read: numpy." +
                 (np_fromfile <= np_loadtxt ? "fromfile" : "loadtxt"));
}
BENCHMARK(BM_AllanWholeCommand)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
