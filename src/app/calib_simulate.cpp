#include "memsnav/app/calib_simulate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <random>
#include <sstream>

#include "memsnav/app/request.hpp"
#include "memsnav/calib/multi_position.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "memsnav/sim/trajectory.hpp"

namespace memsnav::app {
namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(tok);
  return out;
}

// The test bed's own simulator (src/sim) swept in temperature: stationary, ambient ramp, the gyro's
// TEMP pin through the ADC as gyro_temp_counts (report 4.5.3). Truth tempco in the header.
SimulateResult testbed_thermal(const SimulateRequest& a) {
  const sensor::TestBedConfig cfg = io::load_testbed("testbed-2007");
  if (!cfg.gyroscope.temperature_sensor) throw InputError("testbed-2007", 0, "temperature_sensor", "gyro profile has no TEMP pin");
  sim::SimConfig sc;
  sc.switches = sim::ErrorSwitches::none();
  for (const char* n : {"white_noise", "output_filter", "unit_bias", "temperature", "adc_quantisation", "adc_clipping"})
    sc.switches.set(n, true);
  sc.params.temperature.ambient_K = units::degC_to_K(a.ambient_degC);
  sc.params.temperature.ambient_ramp_K_per_s = a.ramp_K_per_s;
  sc.seed = a.seed;
  sc.duration_s = a.duration_s;
  sim::TestBedSimulator sim(cfg, std::shared_ptr<const sim::Trajectory>(sim::make_stationary(a.duration_s)), sc);
  const auto& L = sim.layout();
  const std::size_t ig = *L.find("gyro_z_counts"), iT = *L.find("gyro_temp_counts");
  const double counts_per_V = (std::pow(2.0, cfg.adc.bits) - 1.0) / cfg.adc.vref_V;
  const double tc = sim.unit().gyro.zero_tempco_V_per_K;
  std::ostringstream os;
  os << "# simulated test bed (testbed-2007), stationary, ambient " << a.ambient_degC << " degC + " << a.ramp_K_per_s
     << " K/s, warm-up " << sc.params.temperature.warmup_rise_K << " K / " << sc.params.temperature.warmup_tau_s << " s, seed " << a.seed
     << "\n# truth_gyro_zero_tempco_V_per_K: " << fmt::format("{:.9g}", tc)
     << "\n# truth_gyro_zero_tempco_counts_per_K: " << fmt::format("{:.9g}", tc * counts_per_V) << "\nt_s,gyro_z_counts,gyro_temp_counts,die_T_K\n";
  Frame f;
  std::size_t n = 0;
  while (sim.next(f)) {
    os << fmt::format("{:.4f},{:.3f},{:.3f},{:.4f}\n", static_cast<double>(f.t_ns) * 1e-9, f.value[ig], f.value[iT], sim.temperature_K());
    ++n;
  }
  io::write_file_atomic(a.out, os.str());
  return {{a.out}, fmt::format("wrote {} ({} frames; truth gyro zero tempco {:.4g} mV/K = {:.4g} counts/K, seed {})", a.out, n,
                               tc * 1e3, tc * counts_per_V, a.seed)};
}

SimulateResult multi_position(const SimulateRequest& a) {
  calib::SyntheticImuSpec sp;
  sp.seed = a.seed;
  sp.poses = a.poses;
  sp.init_still_s = 50.0;
  sp.acc_truth = calib::acc_model((Eigen::VectorXd(9) << 0.004, -0.009, 0.02, 0.00241, 0.00243, 0.00240, 33120.0, 33270.0, 32360.0).finished());
  sp.gyro_truth = calib::gyro_model((Eigen::VectorXd(9) << 0.006, 0.001, 0.008, -0.05, 0.025, -0.0025, 2.09e-4, 2.10e-4, 2.095e-4).finished(),
                                    Eigen::Vector3d(32777.0, 32460.0, 32512.0));
  const auto sim = calib::simulate_multi_position(sp);
  std::ostringstream oa, og;
  for (std::size_t i = 0; i < sim.t_s.size(); ++i) {
    oa << fmt::format("{:.6f} {:.3f} {:.3f} {:.3f}\n", sim.t_s[i] + 0.01, sim.acc_raw[i](0), sim.acc_raw[i](1), sim.acc_raw[i](2));
    og << fmt::format("{:.6f} {:.3f} {:.3f} {:.3f}\n", sim.t_s[i] + 0.01, sim.gyro_raw[i](0), sim.gyro_raw[i](1), sim.gyro_raw[i](2));
  }
  SimulateResult r{{a.out + "_acc.mat", a.out + "_gyro.mat", a.out + "_truth_acc.calib", a.out + "_truth_gyro.calib"}, ""};
  io::write_file_atomic(r.files[0], oa.str());
  io::write_file_atomic(r.files[1], og.str());
  io::write_imu_tk_calib(r.files[2], sp.acc_truth);
  io::write_imu_tk_calib(r.files[3], sp.gyro_truth);
  r.summary = fmt::format("wrote {}_acc.mat, _gyro.mat ({} samples, 100 Hz, 50 s still + {} poses, seed {}) and the truth as "
                          "_truth_acc.calib / _truth_gyro.calib", a.out, sim.t_s.size(), a.poses, a.seed);
  return r;
}

// ADXRS150-like: 2.5 V null, 12.5 mV/(deg/s) (+0.8 % on positive rates), 2 mV/(m/s^2) g-sensitivity,
// 10-bit ADC noise; the table tilts by 10 deg on the last plateaus.
SimulateResult rate_table(const SimulateRequest& a) {
  std::mt19937_64 eng(a.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  const std::vector<double> rates = {0, 20, 50, 100, 150, -20, -50, -100, -150, 0, 60, -60};
  std::ostringstream os;
  os << "# simulated rate table, seed " << a.seed << "\n# rates_dps: 0,20,50,100,150,-20,-50,-100,-150,0,60,-60\nt_s,gyro_V,f_mps2\n";
  double t = 0.0, prev = 0.0;
  for (std::size_t p = 0; p < rates.size(); ++p) {
    const double f = p >= 9 ? units::kStandardGravity * std::sin(units::deg_to_rad(10.0)) : 0.0;
    for (int k = 0; k < 1000; ++k, t += 0.01) {
      const double r = k < 200 ? prev + (rates[p] - prev) * k / 200.0 : rates[p];
      const double sf = r >= 0 ? 12.55e-3 : 12.45e-3;
      const double v = 2.5 + sf * r + 2e-3 * (k < 200 ? 0.0 : f) + 0.6e-3 * nd(eng) + (k < 200 ? 0.05 * nd(eng) : 0.0);
      os << fmt::format("{:.2f},{:.6f},{:.4f}\n", t, v, k < 200 ? 0.0 : f);
    }
    prev = rates[p];
  }
  io::write_file_atomic(a.out, os.str());
  return {{a.out}, fmt::format("wrote {} (12 plateaus of 8 s; truth SF+ 12.55, SF- 12.45 mV/(deg/s), g-sens 2 mV/(m/s^2), seed {})",
                               a.out, a.seed)};
}

SimulateResult tumble(const SimulateRequest& a) {
  calib::TumbleSimSpec sp;
  sp.axes = a.axes;
  sp.sequence = split(a.sequence);
  sp.seed = a.seed;
  sp.pose_tilt_deg = a.tilt_deg;
  // ADXL203-like in volts: 2.5 V zero, 1 V/g, small cross-axis; 2 mV noise.
  sp.M << 1.010, 0.012, -0.008, -0.006, 0.985, 0.010, 0.004, -0.011, 1.020;
  sp.bias = Eigen::Vector3d(2.49, 2.52, 2.47);
  const calib::TumbleSim ts = calib::simulate_tumble(sp);
  std::ostringstream os;
  os << "# simulated tumble, seed " << a.seed << ", poses " << a.sequence << ", tilt " << a.tilt_deg << " deg\n";
  os << "# truth_bias_V: 2.49, 2.52, 2.47\n# truth_M_V_per_g: 1.010 0.012 -0.008; -0.006 0.985 0.010; 0.004 -0.011 1.020\n";
  const char* nm[3] = {"acc_x_V", "acc_y_V", "acc_z_V"};
  os << "t_s";
  for (int k = 0; k < a.axes; ++k) os << "," << nm[k];
  os << "\n";
  for (std::size_t i = 0; i < ts.t_s.size(); ++i) {
    os << fmt::format("{:.3f}", ts.t_s[i]);
    for (int k = 0; k < a.axes; ++k) os << fmt::format(",{:.6f}", ts.v[i](k));
    os << "\n";
  }
  io::write_file_atomic(a.out, os.str());
  return {{a.out}, fmt::format("wrote {} ({} samples at 100 Hz, {} poses, seed {})", a.out, ts.t_s.size(), sp.sequence.size(), a.seed)};
}

SimulateResult thermal(const SimulateRequest& a) {
  std::mt19937_64 eng(a.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  const sensor::TemperatureSensor ts;
  std::ostringstream os;
  os << "# simulated temperature sweep 0..50 degC, seed " << a.seed
     << "\n# truth: bias_V = 2.5 + 2e-3 dT - 4e-5 dT^2, dT = T - 298 K\nt_s,temp_V,gyro_V\n";
  for (int i = 0; i < 36000; ++i) {
    const double t = 0.1 * i;
    const double Tk = 273.15 + 50.0 * (0.5 - 0.5 * std::cos(units::kPi * t / 3600.0));
    const double dT = Tk - 298.0;
    const double v = 2.5 + 2e-3 * dT - 4e-5 * dT * dT + 1e-3 * nd(eng);
    const double tv = ts.V_at_ref + ts.scale_V_per_K * (Tk - ts.T_ref_K) + 0.5e-3 * nd(eng);
    os << fmt::format("{:.1f},{:.6f},{:.6f}\n", t, tv, v);
  }
  io::write_file_atomic(a.out, os.str());
  return {{a.out}, fmt::format("wrote {} (1 h sweep 0..50 degC at 10 Hz, seed {})", a.out, a.seed)};
}

}  // namespace

SimulateResult calib_simulate(const SimulateRequest& a) {
  if (a.what == "multi-position") return multi_position(a);
  if (a.what == "rate-table") return rate_table(a);
  if (a.what == "testbed-thermal") return testbed_thermal(a);
  if (a.what == "tumble") return tumble(a);
  if (a.what == "thermal") return thermal(a);
  throw RequestError("what", "multi-position | rate-table | thermal | testbed-thermal | tumble");
}

}  // namespace memsnav::app
