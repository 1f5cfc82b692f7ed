// The 15-state ZUPT filter ("zupt-ins") end to end from CSV: open_source("csv:FILE") -> ImuConverter ->
// InsNavigator::push (strapdown, block covariance propagation, adaptive detector, ZUPT+ZARU through
// ins::apply_update), in samples per second of CPU time (per core). Baselines measured in the same
// run: (1) the reading and conversion alone (what the filter adds to it), (2) the same filter with the
// covariance propagated by the naive dense product Phi P Phi' + Q (what the block structure saves),
// (3) the textbook filter: dense Phi P Phi' + Q and the dense Joseph update (I - K H) P (I - K H)' +
// K R K' with K = P H' S^-1 (fixed-size Eigen throughout; what the block and selection structure of
// ins::propagate_covariance and ins::apply_update save together).
// Run: cmake --build build/release --target memsnav_bench
//      build/release/bin/memsnav_bench --benchmark_filter=Nav
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Cholesky>

#include "baselines.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/eskf.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/ins_navigator.hpp"

namespace {
namespace fs = std::filesystem;
using namespace memsnav;

constexpr std::size_t kRows = 400'000;  // 2000 s at 200 Hz

// A foot-like recording at 200 Hz: 0.5 s still, 0.6 s swing, noise of a consumer MEMS IMU.
fs::path csv_file() {
  static const fs::path p = [] {
    const fs::path f = fs::temp_directory_path() / ("memsnav_bench_nav_" + std::to_string(::getuid()) + ".csv");
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n01;
    std::ofstream out(f, std::ios::binary);
    std::string s = "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps\n";
    char buf[32];
    const auto put = [&](double v, char sep) {
      s.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9).ptr);
      s += sep;
    };
    for (std::size_t i = 0; i < kRows; ++i) {
      const double t = static_cast<double>(i) / 200.0, tau = std::fmod(t, 1.1);
      const double ph = tau < 0.5 ? 0.0 : std::sin(2.0 * std::numbers::pi * (tau - 0.5) / 0.6);
      put(t, ',');
      put(8.0 * ph + 0.02 * n01(rng), ',');
      put(1.0 * ph + 0.02 * n01(rng), ',');
      put(-9.80665 + 5.0 * ph * ph + 0.02 * n01(rng), ',');
      put(0.5 * ph + 0.002 * n01(rng), ',');
      put(4.0 * ph + 0.002 * n01(rng), ',');
      put(0.2 * ph + 0.002 * n01(rng), '\n');
      if (s.size() > (1U << 20)) {
        out << s;
        s.clear();
      }
    }
    out << s;
    return f;
  }();
  return p;
}

enum class Work { read_only, filter, filter_dense, filter_textbook };

nav::NavConfig with_foot_sigmas(nav::NavConfig c) {  // what InsNavigator does with sigmas left at 0
  c.detector.sigma_a_mps2 = 0.01;
  c.detector.sigma_w_radps = 1.745e-3;
  return c;
}

// The textbook Joseph update on dense fixed-size matrices, the error injected as ins::apply_update does.
void textbook_update(nav::ins::InsState& x, const nav::ins::Update& u) {
  using namespace nav::ins;
  using Mat6S = Eigen::Matrix<double, 6, kStates>;
  const Mat6S H = u.H;
  const Eigen::Matrix<double, 6, 6> R = u.R;
  const Eigen::Matrix<double, 6, 6> S = H * x.P * H.transpose() + R;
  const Eigen::Matrix<double, kStates, 6> K = Eigen::LLT<Eigen::Matrix<double, 6, 6>>(S).solve(H * x.P).transpose();
  const ErrorVector dx = K * u.r;
  const ErrorCov IKH = ErrorCov::Identity() - K * H;
  const ErrorCov P = IKH * x.P * IKH.transpose() + K * R * K.transpose();
  x.P = 0.5 * (P + P.transpose());
  x.p_nb_n += dx.segment<3>(kPos);
  x.v_nb_n += dx.segment<3>(kVel);
  x.q_nb = (rotation_vector_to_quaternion(dx.segment<3>(kAtt)) * x.q_nb).normalized();
  x.b_a += dx.segment<3>(kAccBias);
  x.b_g += dx.segment<3>(kGyroBias);
}

// Dense propagation for the baselines: the same filter with Phi P Phi' + Q formed as full products,
// the update through ins::apply_update or (textbook) textbook_update.
struct DenseFilter {
  DenseFilter(nav::NavConfig c, bool tb) : cfg(with_foot_sigmas(c)), eskf(c.noise, c.gravity_mps2), textbook(tb) {
    nav::ins::InsState x;
    x.P = nav::ins::initial_covariance(nav::ins::InitialSigmas{});
    eskf.initialize(x);
  }
  void push(const nav::ImuSample& s) {
    const auto inc = b.push(s, eskf.state().b_a, eskf.state().b_g);
    if (!inc) return;
    auto& x = eskf.state();
    const Eigen::Matrix3d R = x.q_nb.toRotationMatrix();
    const Eigen::Vector3d f_n = nav::ins::strapdown_step(x, *inc, cfg.gravity_mps2);
    const nav::ins::ErrorCov phi = nav::ins::transition_matrix(R, f_n, inc->dt);
    x.P = phi * x.P * phi.transpose() + nav::ins::process_noise(cfg.noise, inc->dt);
    const auto d = det->push(s);
    if (!d.still) return;
    const auto u = nav::ins::zupt_zaru_update(x, s.w_ib_b, cfg.aiding.zupt_sigma_mps, cfg.aiding.foot_zaru_sigma_radps);
    if (textbook)
      textbook_update(x, u);
    else
      eskf.update(u);
  }
  nav::NavConfig cfg;
  nav::ins::Eskf eskf;
  bool textbook;
  nav::ins::IncrementBuilder b;
  std::optional<nav::ZeroVelocityDetector> det{std::in_place, cfg.detector, cfg.noise, cfg.gravity_mps2, 200.0,
                                               nav::kImuAxes};
};

double run_once(Work w, std::size_t& samples, double& checksum) {
  const nav::NavConfig cfg;
  const double t0 = bench::thread_cpu_seconds();
  auto src = io::open_source("csv:" + csv_file().string());
  const nav::ImuConverter conv(src->layout(), nav::FrontEnd{}, "bench");
  nav::InsNavigator ins(cfg, nav::InsNavigator::Mode::zupt);
  DenseFilter dense(cfg, w == Work::filter_textbook);
  Frame f;
  nav::ImuSample s;
  samples = 0;
  while (src->next(f)) {
    conv.convert(f, s);
    if (w == Work::filter) ins.push(s);
    if (w == Work::filter_dense || w == Work::filter_textbook) dense.push(s);
    checksum += s.f_ib_b.x();
    ++samples;
  }
  if (w == Work::filter) checksum += ins.ins_state().p_nb_n.norm() + static_cast<double>(ins.zupt_count());
  if (w == Work::filter_dense || w == Work::filter_textbook) checksum += dense.eskf.state().p_nb_n.norm();
  return bench::thread_cpu_seconds() - t0;
}

void BM_NavZuptInsFromCsv(benchmark::State& state) {
  std::size_t n = 0;
  double sum = 0.0, filt = 0.0, read = 0.0, dense = 0.0, textbook = 0.0;
  for (auto _ : state) {
    filt += run_once(Work::filter, n, sum);
    read += run_once(Work::read_only, n, sum);
    dense += run_once(Work::filter_dense, n, sum);
    textbook += run_once(Work::filter_textbook, n, sum);
    state.SetIterationTime(filt / static_cast<double>(state.iterations() ? state.iterations() : 1));
  }
  benchmark::DoNotOptimize(sum);
  const double it = static_cast<double>(state.iterations()), ns = static_cast<double>(n);
  state.counters["samples"] = ns;
  state.counters["samples_per_s_per_core"] = ns * it / filt;
  state.counters["read_only_samples_per_s"] = ns * it / read;
  state.counters["dense_P_samples_per_s"] = ns * it / dense;
  state.counters["filter_share_of_time"] = (filt - read) / filt;
  state.counters["textbook_samples_per_s"] = ns * it / textbook;
  state.counters["speedup_vs_dense_P"] = dense / filt;
  state.counters["speedup_vs_textbook"] = textbook / filt;
  state.SetLabel(bench::machine_label() + " (Eigen on the same ISA); CPU time of one thread; baselines: read+convert alone, "
                 "dense Phi P Phi', textbook (dense Phi P Phi' and dense Joseph)");
}
BENCHMARK(BM_NavZuptInsFromCsv)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
