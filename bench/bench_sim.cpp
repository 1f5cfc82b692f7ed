// Throughput of the test-bed simulator (docs/simulator.md). A "sample" is one channel value; a frame of
// the report_2007 preset has 4 (acc_x, acc_y, gyro_z, gyro_temp), all_on 5 (+ supply_V).
//   build/release/bin/memsnav_bench --benchmark_filter=Sim --benchmark_min_time=0.2
// Every benchmark generates 4096 frames and, alternately in the same run (bench/baselines.hpp,
// PairTimer, CPU seconds of the benchmark thread), the bare random numbers those 4096 frames draw with
// the switches in force (normals for white noise, bias instability, random walk, the temperature pin
// and the supply; uniforms for timing and spikes; same xoshiro256**/polar generators, one stream per
// source as the simulator has). Counters: samples_per_s (channel values per CPU second), frames_per_s,
// bare_rng_samples_per_s and ratio_vs_bare_rng = bare-RNG time / simulator time for the same frames
// (0.5: a frame costs twice its random numbers).
// * Sim_Stationary_Report2007 / Sim_Cart_Report2007 / Sim_Walk_Report2007 / Sim_Stationary_AllOn: the
//   bulk generate() path.
// * Sim_Next_Report2007: the Source::next() path (one virtual call per frame).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "baselines.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sim/fast_rng.hpp"
#include "memsnav/sim/testbed_sim.hpp"

namespace {

using namespace memsnav;
using namespace memsnav::sim;

const sensor::TestBedConfig& bench_testbed() {
  static const sensor::TestBedConfig cfg = io::load_testbed("testbed-2007");
  return cfg;
}

constexpr std::size_t kChunk = 4096;

// The random numbers one frame draws: per-frame normals and uniforms with these switches and channels.
class BareRng {
 public:
  BareRng(const ErrorSwitches& sw, const Layout& layout) {
    const bool temp = layout.find("gyro_temp_counts").has_value();
    noise_ = sw.white_noise;
    bias_ = sw.bias_instability;
    walk_ = sw.random_walk;
    temp_ = temp && sw.white_noise;
    supply_ = sw.supply_ripple;
    timing_ = sw.timing_jitter || sw.timing_gaps;
    spikes_ = sw.noise_spikes;
    for (std::uint64_t k = 0; k < 13; ++k) r_[k] = FastRng(42, k);
  }
  double frames(std::size_t n) {
    double acc = 0.0;
    for (std::size_t f = 0; f < n; ++f) {
      for (int i = 0; i < 3; ++i) {
        if (noise_) acc += r_[i].normal();
        if (bias_) acc += r_[3 + i].normal();
        if (walk_) acc += r_[6 + i].normal();
        if (spikes_) acc += r_[9].uniform();
      }
      if (temp_) acc += r_[10].normal();
      if (supply_) acc += r_[11].normal();
      if (timing_) acc += r_[12].uniform() + r_[12].uniform_pm1();
    }
    return acc;
  }

 private:
  FastRng r_[13];
  bool noise_, bias_, walk_, temp_, supply_, timing_, spikes_;
};

void finish(benchmark::State& state, const memsnav::bench::PairTimer& t, std::size_t channels) {
  memsnav::bench::set_pair_counters(state, t, static_cast<double>(kChunk * channels), "samples_per_s", "bare_rng");
  state.counters["frames_per_s"] = static_cast<double>(kChunk * t.pairs()) / t.job_seconds();
  state.SetLabel(memsnav::bench::machine_label());
}

void run_bulk(benchmark::State& state, std::shared_ptr<const Trajectory> tr, const ErrorSwitches& sw) {
  SimConfig sc;
  sc.switches = sw;
  sc.seed = 42;
  auto sim = std::make_unique<TestBedSimulator>(bench_testbed(), tr, sc);
  const std::size_t ch = sim->layout().size();
  BareRng bare(sw, sim->layout());
  std::vector<Frame> buf(kChunk);
  memsnav::bench::PairTimer t;
  const auto job = [&] {
    std::size_t n = sim->generate(kChunk, buf.data());
    while (n < kChunk) {  // trajectory ended: start a new recording (rare)
      sim = std::make_unique<TestBedSimulator>(bench_testbed(), tr, sc);
      n += sim->generate(kChunk - n, buf.data() + n);
    }
    benchmark::DoNotOptimize(buf.data());
  };
  for (auto _ : state) state.SetIterationTime(t.run(job, [&] { benchmark::DoNotOptimize(bare.frames(kChunk)); }));
  finish(state, t, ch);
}

void Sim_Stationary_Report2007(benchmark::State& state) {
  run_bulk(state, make_stationary(1e8), ErrorSwitches::report_2007());
}
BENCHMARK(Sim_Stationary_Report2007)->UseManualTime();

void Sim_Stationary_AllOn(benchmark::State& state) { run_bulk(state, make_stationary(1e8), ErrorSwitches::all_on()); }
BENCHMARK(Sim_Stationary_AllOn)->UseManualTime();

void Sim_Cart_Report2007(benchmark::State& state) {
  run_bulk(state, make_named("cart-x"), ErrorSwitches::report_2007());
}
BENCHMARK(Sim_Cart_Report2007)->UseManualTime();

void Sim_Walk_Report2007(benchmark::State& state) {
  WalkParams p;
  p.steps = 100000;
  run_bulk(state, make_walk(p), ErrorSwitches::report_2007());
}
BENCHMARK(Sim_Walk_Report2007)->UseManualTime();

void Sim_Next_Report2007(benchmark::State& state) {
  SimConfig sc;
  sc.switches = ErrorSwitches::report_2007();
  sc.seed = 42;
  TestBedSimulator sim(bench_testbed(), make_stationary(1e8), sc);
  Source& src = sim;
  BareRng bare(sc.switches, src.layout());
  Frame f;
  memsnav::bench::PairTimer t;
  const auto job = [&] {
    for (std::size_t k = 0; k < kChunk; ++k) {
      src.next(f);
      benchmark::DoNotOptimize(f.value[0]);
    }
  };
  for (auto _ : state) state.SetIterationTime(t.run(job, [&] { benchmark::DoNotOptimize(bare.frames(kChunk)); }));
  finish(state, t, src.layout().size());
}
BENCHMARK(Sim_Next_Report2007)->UseManualTime();

}  // namespace
