// The experiments' processing methods: legacy pipeline variants and any navigator, through the Navigator seam.
#include "memsnav/experiment/methods.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <stdexcept>

#include "memsnav/core/units.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/planar_ekf.hpp"
#include "memsnav/theory/error_growth.hpp"

namespace memsnav::experiment {
namespace {

double mean_counts(const std::vector<double>& v, std::size_t b, std::size_t e) {
  double s = 0.0;
  for (std::size_t i = b; i < e; ++i) s += v[i];
  return s / static_cast<double>(e - b);
}

// Integration of data frames [d0, end) by a navigator, each frame through the conversion stage with
// the calibration `bias`. block_bias (recal-50): the pipeline's bias is fixed, so a block's different
// bias is applied by shifting that block's counts.
Track run_navigator(const Recording& rec, const std::string& name, const legacy::Params& p, const legacy::Bias& bias,
                    std::size_t d0, const std::vector<legacy::Bias>* block_bias, std::size_t block,
                    const NavigatorAids& aids = {}) {
  nav::NavConfig cfg = aids.config ? *aids.config : nav::NavConfig{};
  cfg.front_end = nav::front_end(p);
  cfg.threshold_mps2 = p.threshold_mps2;
  const std::unique_ptr<nav::Navigator> navigator = nav::make_navigator(name, cfg);
  if (!navigator) throw std::invalid_argument("process: unknown navigator '" + name + "' (" + nav::navigator_list() + ")");
  static const Layout layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  nav::ImuConverter conv(layout, cfg.front_end, "experiment");
  nav::NavInit init;
  init.t_ns = rec.t_ns[d0];
  init.calibration = nav::calibration_from(bias);
  conv.set_calibration(init.calibration);
  navigator->reset(init);
  Track tr;
  tr.bias_acc_x_V = bias.acc_x_V;
  tr.bias_acc_y_V = bias.acc_y_V;
  tr.bias_gyro_V = bias.gyro_V;
  const std::size_t n = rec.size() - d0;
  tr.x_m.reserve(n);
  tr.y_m.reserve(n);
  tr.heading_deg.reserve(n);
  const double vpc = p.volts_per_count();
  Frame f;
  nav::ImuSample s;
  const bool events = aids.still_events && rec.still.size() == rec.size();
  const auto latency_ns = static_cast<std::int64_t>(std::llround(aids.still_latency_s * 1e9));
  bool signalled = false;
  std::int64_t rest_since = rec.t_ns[d0];
  for (std::size_t i = 0; i < n; ++i) {
    if (events) {
      const bool at_rest = rec.still[d0 + i] != 0;
      if (!at_rest || i == 0 || rec.still[d0 + i - 1] == 0) rest_since = rec.t_ns[d0 + i];
      if (!at_rest && signalled) {
        signalled = false;
        navigator->still_end(rec.t_ns[d0 + i]);
      } else if (at_rest && !signalled && rec.t_ns[d0 + i] - rest_since >= latency_ns) {
        signalled = true;
        navigator->still_start(rec.t_ns[d0 + i]);
      }
    }
    double ax = rec.acc_x_counts[d0 + i], ay = rec.acc_y_counts[d0 + i], g = rec.gyro_counts[d0 + i];
    if (block_bias) {
      const legacy::Bias& bb = (*block_bias)[i / block];
      ax -= (bb.acc_x_V - bias.acc_x_V) / vpc;
      ay -= (bb.acc_y_V - bias.acc_y_V) / vpc;
      g -= (bb.gyro_V - bias.gyro_V) / vpc;
    }
    f.t_ns = rec.t_ns[d0 + i];
    f.value[0] = ax;
    f.value[1] = ay;
    f.value[2] = g;
    conv.convert(f, s);
    navigator->push(s);
    const nav::NavState st = navigator->state_without_covariance();
    tr.x_m.push_back(st.p_nb_n.x());
    tr.y_m.push_back(st.p_nb_n.y());
    tr.heading_deg.push_back(navigator->heading_deg());
  }
  return tr;
}

Track run_legacy(const Recording& rec, const legacy::Params& p, const legacy::Bias& bias, std::size_t d0,
                 const std::vector<legacy::Bias>* block_bias = nullptr, std::size_t block = 0) {
  return run_navigator(rec, "legacy", p, bias, d0, block_bias, block);
}

}  // namespace

nav::NavConfig twin_nav_config(const sensor::TestBedConfig& tb, const sim::ErrorSwitches& sw,
                               const sim::ErrorParams& par) {
  nav::NavConfig c;
  c.front_end = nav::front_end(tb);
  const double dt = tb.sample_interval_s;
  c.rate_hz = 1.0 / dt;
  const ModelNoise mn = model_noise(tb, sw, par);
  // AR(1) components: a short correlation is white of density^2 = sigma^2 dt (1 + rho) / (1 - rho) (the
  // velocity random walk it produces); a long one (Gauss-Markov bias) a bias random walk 2 sigma^2 / tau.
  const auto densities = [dt](const std::vector<theory::NoiseComponent>& cs, double& white2, double& walk2) {
    white2 = walk2 = 0.0;
    for (const auto& k : cs) {
      if (k.rho < 0.9) {
        white2 += k.sigma_si * k.sigma_si * dt * (1.0 + k.rho) / (1.0 - k.rho);
      } else {
        const double tau = -dt / std::log(k.rho);
        walk2 += 2.0 * k.sigma_si * k.sigma_si / tau;
      }
    }
  };
  double aw = 0.0, ar = 0.0, gw = 0.0, gr = 0.0;
  densities(mn.accel_all, aw, ar);
  densities(mn.gyro_all, gw, gr);
  const double acc_sens = tb.accelerometer.sensitivity_V_per_si.nominal();
  const double gyr_sens = tb.gyroscope.sensitivity_V_per_si.nominal();
  if (sw.random_walk) {
    ar += std::pow(par.accel_random_walk_V_per_sqrt_s / acc_sens, 2);
    gr += std::pow(par.gyro_random_walk_V_per_sqrt_s / gyr_sens, 2);
  }
  // With quantisation, one ADC count (as a uniform error) is the floor of the white figures: below
  // it quantisation is not dithered and its error is a slowly varying offset rather than white.
  const double acc_lsb = tb.adc.volts_per_count() / acc_sens, gyr_lsb = tb.adc.volts_per_count() / gyr_sens;
  const double q = sw.adc_quantisation ? dt / 12.0 : 0.0;
  c.noise.accelerometer_noise_density = std::sqrt(std::max({aw, acc_lsb * acc_lsb * q, 1e-16}));
  c.noise.gyroscope_noise_density = std::sqrt(std::max({gw, gyr_lsb * gyr_lsb * q, 1e-16}));
  c.noise.accelerometer_random_walk = std::sqrt(std::max(ar, 1e-12));
  c.noise.gyroscope_random_walk = std::sqrt(std::max(gr, 1e-16));
  // A stop is exact on the bench; 2 mm/s covers cart vibration and the RC filter's settling. The
  // gyro reading at rest is its bias plus the white figure above (per sample).
  c.aiding.zupt_sigma_mps = 0.002;
  c.aiding.zaru_sigma_radps = c.noise.gyroscope_noise_density / std::sqrt(dt);
  c.detector = nav::planar::adc_planar_detector(c.front_end);
  return c;
}

Track process(const Recording& rec, const Method& method, const legacy::Params& params_in, std::size_t M,
              double threshold_mps2, const NavigatorAids& aids) {
  if (M == 0) throw std::invalid_argument("process: calibration points must be > 0");
  if (rec.acc_x_counts.size() != rec.size() || rec.acc_y_counts.size() != rec.size() ||
      rec.gyro_counts.size() != rec.size())
    throw std::invalid_argument("process: channel lengths differ");
  if (rec.size() < 2 * M + 2) throw std::invalid_argument("process: recording shorter than calibration + 2 frames");
  const std::size_t d0 = 2 * M;
  const double vpc = params_in.volts_per_count();
  legacy::Params p = params_in;
  // Report 5.3: gyro on the first M frames, accelerometers on the next M.
  legacy::Bias bias;
  bias.gyro_V = mean_counts(rec.gyro_counts, 0, M) * vpc;
  bias.acc_x_V = mean_counts(rec.acc_x_counts, M, 2 * M) * vpc;
  bias.acc_y_V = mean_counts(rec.acc_y_counts, M, 2 * M) * vpc;
  switch (method.variant) {
    case Variant::legacy:
      p.threshold_mps2 = threshold_mps2;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Variant::legacy_threshold:
      p.threshold_mps2 = kReportThreshold_mps2;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Variant::legacy_nothreshold:
      p.threshold_mps2 = 0.0;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Variant::whole_bias: {
      p.threshold_mps2 = 0.0;
      const std::size_t e = rec.size();
      legacy::Bias wb{mean_counts(rec.acc_x_counts, d0, e) * vpc, mean_counts(rec.acc_y_counts, d0, e) * vpc,
                      mean_counts(rec.gyro_counts, d0, e) * vpc};
      return run_legacy(rec, p, wb, d0, nullptr, 0);
    }
    case Variant::recal_50: {
      p.threshold_mps2 = 0.0;
      const std::size_t n = rec.size() - d0, block = 50;
      std::vector<legacy::Bias> blocks;
      for (std::size_t b = 0; b < n; b += block) {
        const std::size_t e = std::min(n, b + block);
        blocks.push_back({mean_counts(rec.acc_x_counts, d0 + b, d0 + e) * vpc,
                          mean_counts(rec.acc_y_counts, d0 + b, d0 + e) * vpc,
                          mean_counts(rec.gyro_counts, d0 + b, d0 + e) * vpc});
      }
      return run_legacy(rec, p, blocks.front(), d0, &blocks, block);
    }
    case Variant::navigator:
      p.threshold_mps2 = 0.0;
      return run_navigator(rec, method.navigator, p, bias, d0, nullptr, 0, aids);
  }
  throw std::invalid_argument("process: unknown method");
}

}  // namespace memsnav::experiment
