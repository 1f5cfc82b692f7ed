// The experiments' processing methods (legacy pipeline variants and a modern strapdown integration).
#include "memsnav/experiment/methods.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::experiment {
namespace {

double mean_counts(const std::vector<double>& v, std::size_t b, std::size_t e) {
  double s = 0.0;
  for (std::size_t i = b; i < e; ++i) s += v[i];
  return s / static_cast<double>(e - b);
}

// Legacy integration of data frames [d0, end) with per-frame count offsets (recal-50): the pipeline's
// bias is fixed, so a block's different bias is applied by shifting that block's counts.
Track run_legacy(const Recording& rec, const legacy::Params& p, const legacy::Bias& bias, std::size_t d0,
                 const std::vector<legacy::Bias>* block_bias, std::size_t block) {
  legacy::Integrator integ(p, bias);
  Track tr;
  tr.bias_acc_x_V = bias.acc_x_V;
  tr.bias_acc_y_V = bias.acc_y_V;
  tr.bias_gyro_V = bias.gyro_V;
  const std::size_t n = rec.size() - d0;
  tr.x_m.reserve(n);
  tr.y_m.reserve(n);
  tr.heading_deg.reserve(n);
  const double vpc = p.volts_per_count();
  for (std::size_t i = 0; i < n; ++i) {
    double ax = rec.acc_x_counts[d0 + i], ay = rec.acc_y_counts[d0 + i], g = rec.gyro_counts[d0 + i];
    if (block_bias) {
      const legacy::Bias& bb = (*block_bias)[i / block];
      ax -= (bb.acc_x_V - bias.acc_x_V) / vpc;
      ay -= (bb.acc_y_V - bias.acc_y_V) / vpc;
      g -= (bb.gyro_V - bias.gyro_V) / vpc;
    }
    integ.push(rec.t_ns[d0 + i], ax, ay, g);
    const auto r = integ.result();
    tr.x_m.push_back(r.x_m);
    tr.y_m.push_back(r.y_m);
    tr.heading_deg.push_back(r.heading_deg);
  }
  return tr;
}

// Strapdown in the plane: heading by the trapezoidal rule, body acceleration rotated into n at every
// sample (clockwise heading: body x at psi points to (cos psi, sin psi) in n), trapezoidal velocity and
// position.
Track run_modern(const Recording& rec, const legacy::Params& p, const legacy::Bias& bias, std::size_t d0) {
  Track tr;
  tr.bias_acc_x_V = bias.acc_x_V;
  tr.bias_acc_y_V = bias.acc_y_V;
  tr.bias_gyro_V = bias.gyro_V;
  const double vpc = p.volts_per_count();
  const auto accel = [&](std::size_t i, double psi, double& an_x, double& an_y) {
    const double bx = units::g_to_mps2((rec.acc_x_counts[i] * vpc - bias.acc_x_V) / p.acc_x_sf_V_per_g);
    const double by = units::g_to_mps2((rec.acc_y_counts[i] * vpc - bias.acc_y_V) / p.acc_y_sf_V_per_g);
    an_x = std::cos(psi) * bx - std::sin(psi) * by;
    an_y = std::sin(psi) * bx + std::cos(psi) * by;
  };
  const auto rate = [&](std::size_t i) {
    return units::dps_to_radps((rec.gyro_counts[i] * vpc - bias.gyro_V) / p.gyro_sf_V_per_dps);
  };
  double psi = 0.0, vx = 0.0, vy = 0.0, x = 0.0, y = 0.0, ax = 0.0, ay = 0.0;
  double r_prev = rate(d0);
  accel(d0, psi, ax, ay);
  tr.x_m.push_back(0.0);
  tr.y_m.push_back(0.0);
  tr.heading_deg.push_back(0.0);
  for (std::size_t i = d0 + 1; i < rec.size(); ++i) {
    const double dt = static_cast<double>(rec.t_ns[i] - rec.t_ns[i - 1]) * 1e-9;
    if (!(dt > 0.0)) throw std::invalid_argument("modern: times must strictly increase");
    const double r = rate(i);
    psi += 0.5 * (r_prev + r) * dt;
    r_prev = r;
    double nx = 0.0, ny = 0.0;
    accel(i, psi, nx, ny);
    const double vx1 = vx + 0.5 * (ax + nx) * dt, vy1 = vy + 0.5 * (ay + ny) * dt;
    x += 0.5 * (vx + vx1) * dt;
    y += 0.5 * (vy + vy1) * dt;
    vx = vx1;
    vy = vy1;
    ax = nx;
    ay = ny;
    tr.x_m.push_back(x);
    tr.y_m.push_back(y);
    tr.heading_deg.push_back(units::rad_to_deg(psi));
  }
  return tr;
}

}  // namespace

Track process(const Recording& rec, Method method, const legacy::Params& params_in, std::size_t M,
              double threshold_mps2) {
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
  switch (method) {
    case Method::legacy:
      p.threshold_mps2 = threshold_mps2;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Method::legacy_threshold:
      p.threshold_mps2 = kReportThreshold_mps2;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Method::legacy_nothreshold:
      p.threshold_mps2 = 0.0;
      return run_legacy(rec, p, bias, d0, nullptr, 0);
    case Method::whole_bias: {
      p.threshold_mps2 = 0.0;
      const std::size_t e = rec.size();
      legacy::Bias wb{mean_counts(rec.acc_x_counts, d0, e) * vpc, mean_counts(rec.acc_y_counts, d0, e) * vpc,
                      mean_counts(rec.gyro_counts, d0, e) * vpc};
      return run_legacy(rec, p, wb, d0, nullptr, 0);
    }
    case Method::recal_50: {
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
    case Method::modern:
      return run_modern(rec, p, bias, d0);
  }
  throw std::invalid_argument("process: unknown method");
}

}  // namespace memsnav::experiment
