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
                    std::size_t d0, const std::vector<legacy::Bias>* block_bias, std::size_t block) {
  nav::NavConfig cfg;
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
  for (std::size_t i = 0; i < n; ++i) {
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
    const nav::NavState st = navigator->state();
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

Track process(const Recording& rec, const Method& method, const legacy::Params& params_in, std::size_t M,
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
      return run_navigator(rec, method.navigator, p, bias, d0, nullptr, 0);
  }
  throw std::invalid_argument("process: unknown method");
}

}  // namespace memsnav::experiment
