#include "memsnav/sim/testbed_sim.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/sim/fast_rng.hpp"

namespace memsnav::sim {

namespace {

constexpr double kTwoPi = 2.0 * units::kPi;


/// exp(-dt / tau) for dt near a cached dt0: exp(-dt0/tau) * exp(-(dt-dt0)/tau), the second factor by a
/// 5th-order series when |(dt-dt0)/tau| < 0.02 (relative error < 1e-13), else std::exp. Keeps the
/// exact discretisation while avoiding a libm call per channel and sample under jitter.
struct ExpCache {
  double tau = 1.0, dt0 = -1.0, e0 = 1.0;
  double operator()(double dt) {
    if (dt0 < 0.0) {
      dt0 = dt;
      e0 = std::exp(-dt / tau);
    }
    const double x = -(dt - dt0) / tau;
    if (std::fabs(x) < 0.02) return e0 * (1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x / 120.0)))));
    return std::exp(-dt / tau);
  }
};

struct ChanState {
  double y = 0.0;       // filtered deterministic output, V
  double u_prev = 0.0;  // unfiltered deterministic output at the previous (sub)step, V
  double x = 0.0;       // coloured white-noise state, V
  double b = 0.0;       // Gauss-Markov bias, V
  double w = 0.0;       // random-walk bias, V
};

}  // namespace

struct TestBedSimulator::Impl {
  sensor::TestBedConfig cfg;
  std::shared_ptr<const Trajectory> traj;
  SimConfig sim;
  ErrorSwitches sw;
  ErrorParams par;
  RecordingInfo info;
  Layout layout;
  UnitDraw unit;

  FastRng rng_timing, rng_noise[3], rng_bias[3], rng_walk[3], rng_spike, rng_supply, rng_temp;

  // Derived constants.
  double tau[3] = {1.0, 1.0, 1.0};      // RC time constants, s
  double fc[3] = {1.0, 1.0, 1.0};       // RC corners, Hz
  double sigma_white[3] = {0.0, 0.0, 0.0};  // V
  double sigma_bias[3] = {0.0, 0.0, 0.0};   // V
  double q_walk[3] = {0.0, 0.0, 0.0};       // V/sqrt(s)
  double spike_lo[3] = {0.0, 0.0, 0.0}, spike_hi[3] = {0.0, 0.0, 0.0};  // V
  double swing_lo[3] = {0.0, 0.0, 0.0}, swing_hi[3] = {0.0, 0.0, 0.0};  // V
  double m00 = 1.0, m01 = 0.0, m10 = 0.0, m11 = 1.0;  // accel axis mixing (cross-axis, misalignment)
  double tilt_c_roll = 1.0, tilt_s_roll = 0.0, tilt_c_pitch = 1.0, tilt_s_pitch = 0.0;
  double regular_interval_s = 0.165;
  double ripple_gain[3] = {1.0, 1.0, 1.0}, ripple_lag[3] = {0.0, 0.0, 0.0};
  double ripple_cos_lag[3] = {1.0, 1.0, 1.0}, ripple_sin_lag[3] = {0.0, 0.0, 0.0};
  double ripple_phase0 = 0.0;
  // Heading trig cache (the heading is constant most of the time).
  mutable double last_psi = 0.0, last_cpsi = 1.0, last_spsi = 0.0;
  double vnom_acc = 5.0, vnom_gyro = 5.0;
  double max_count = 1023.0;
  std::size_t n_adc = 3;
  std::size_t idx_temp = 0, idx_supply = 0;
  bool has_temp = false, has_supply = false;
  double end_s = 0.0;  // last allowed sample time, s
  ExpCache e_rc[2], e_gm;

  // Running state.
  ChanState ch[3];
  bool started = false;
  double t_s = 0.0;
  std::int64_t frames = 0;
  TruthState truth;
  double T_K = sensor::kDatasheetReferenceK;
  double Vs = 5.0;

  Impl(const sensor::TestBedConfig& c, std::shared_ptr<const Trajectory> tr, const SimConfig& s,
       RecordingInfo inf)
      : cfg(c), traj(std::move(tr)), sim(s), sw(s.switches), par(s.params), info(std::move(inf)) {
    if (!traj) throw std::invalid_argument("TestBedSimulator: no trajectory");
    if (!(cfg.adc.bits >= 1 && cfg.adc.bits <= 30) || !(cfg.adc.vref_V > 0.0))
      throw std::invalid_argument("TestBedSimulator: ADC needs 1..30 bits and vref > 0");
    if (!(sim.timing.mean_interval_s > 0.0) || !std::isfinite(sim.timing.mean_interval_s))
      throw std::invalid_argument("TestBedSimulator: mean sample interval must be > 0");
    if (!(sim.timing.jitter_max_s >= 0.0) || sim.timing.jitter_max_s >= 0.5 * sim.timing.mean_interval_s)
      throw std::invalid_argument("TestBedSimulator: jitter must be >= 0 and below half the interval");
    if (!(sim.timing.gap_probability >= 0.0 && sim.timing.gap_probability < 1.0) ||
        !(sim.timing.gap_interval_s > 0.0))
      throw std::invalid_argument("TestBedSimulator: gap probability in [0, 1) and gap interval > 0 needed");
    end_s = sim.duration_s >= 0.0 ? sim.duration_s : traj->duration_s();
    if (!std::isfinite(end_s)) throw std::invalid_argument("TestBedSimulator: duration must be finite");
    if (par.filter_substeps < 1) throw std::invalid_argument("TestBedSimulator: filter_substeps must be >= 1");
    if (!(cfg.accel_C_F > 0.0) || !(cfg.gyro_C_F > 0.0))
      throw std::invalid_argument("TestBedSimulator: the test bed must give both filter capacitors");
    if (!(cfg.supply_V > 0.0)) throw std::invalid_argument("TestBedSimulator: supply must be > 0");

    const std::uint64_t base = 64 * sim.unit_index;
    auto stream = [&](Stream st) { return base + static_cast<std::uint64_t>(st); };
    Engine ue = make_engine(sim.seed, stream(Stream::unit));
    unit = draw_unit(cfg, sw, par, ue);
    rng_timing = FastRng(sim.seed, stream(Stream::timing));
    rng_noise[0] = FastRng(sim.seed, stream(Stream::noise_acc_x));
    rng_noise[1] = FastRng(sim.seed, stream(Stream::noise_acc_y));
    rng_noise[2] = FastRng(sim.seed, stream(Stream::noise_gyro));
    rng_bias[0] = FastRng(sim.seed, stream(Stream::bias_acc_x));
    rng_bias[1] = FastRng(sim.seed, stream(Stream::bias_acc_y));
    rng_bias[2] = FastRng(sim.seed, stream(Stream::bias_gyro));
    rng_walk[0] = FastRng(sim.seed, stream(Stream::walk_acc_x));
    rng_walk[1] = FastRng(sim.seed, stream(Stream::walk_acc_y));
    rng_walk[2] = FastRng(sim.seed, stream(Stream::walk_gyro));
    rng_spike = FastRng(sim.seed, stream(Stream::spikes));
    rng_supply = FastRng(sim.seed, stream(Stream::supply));
    rng_temp = FastRng(sim.seed, stream(Stream::temp_pin));

    const sensor::AnalogSensorProfile& A = cfg.accelerometer;
    const sensor::AnalogSensorProfile& G = cfg.gyroscope;
    const double RA = A.filter_R_ohm.nominal(), RG = G.filter_R_ohm.nominal();
    if (!(RA > 0.0) || !(RG > 0.0)) throw std::invalid_argument("TestBedSimulator: filter resistor missing");
    tau[0] = tau[1] = RA * cfg.accel_C_F;
    tau[2] = RG * cfg.gyro_C_F;
    for (int i = 0; i < 3; ++i) fc[i] = 1.0 / (kTwoPi * tau[i]);
    e_rc[0].tau = tau[0];
    e_rc[1].tau = tau[2];
    e_gm.tau = par.bias_correlation_s > 0.0 ? par.bias_correlation_s : 1.0;

    const ChannelDraw* d[3] = {&unit.acc_x, &unit.acc_y, &unit.gyro};
    const double dens[3] = {sensor::or_zero(A.noise_density_si_per_sqrt_hz), sensor::or_zero(A.noise_density_si_per_sqrt_hz),
                            sensor::or_zero(G.noise_density_si_per_sqrt_hz)};
    for (int i = 0; i < 3; ++i) {
      sigma_white[i] = output_noise_sigma_V(dens[i], d[i]->sensitivity_V_per_si, fc[i]);
      const double S = std::fabs(d[i]->sensitivity_V_per_si);
      spike_lo[i] = S * (i < 2 ? par.accel_spike_min_mps2 : par.gyro_spike_min_radps);
      spike_hi[i] = S * (i < 2 ? par.accel_spike_max_mps2 : par.gyro_spike_max_radps);
      const sensor::AnalogSensorProfile& P = i < 2 ? A : G;
      swing_lo[i] = std::isnan(P.swing_low_V) ? 0.0 : P.swing_low_V;
      double hi = std::isnan(P.swing_high_V) ? cfg.supply_V : P.swing_high_V;
      if ((P.swing_high_tracks_supply || P.ratiometric) && !std::isnan(P.swing_high_V))
        hi += cfg.supply_V - P.supply_nominal_V;
      swing_hi[i] = hi;
      // Ripple reaches the output through the RC filter: steady-state gain and lag at f_ripple.
      if (sw.output_filter) {
        const double wt = kTwoPi * par.ripple_frequency_hz * tau[i];
        ripple_gain[i] = 1.0 / std::sqrt(1.0 + wt * wt);
        ripple_lag[i] = std::atan(wt);
      }
      ripple_cos_lag[i] = std::cos(ripple_lag[i]);
      ripple_sin_lag[i] = std::sin(ripple_lag[i]);
    }
    sigma_bias[0] = sigma_bias[1] = par.accel_bias_instability_V;
    sigma_bias[2] = par.gyro_bias_instability_V;
    q_walk[0] = q_walk[1] = par.accel_random_walk_V_per_sqrt_s;
    q_walk[2] = par.gyro_random_walk_V_per_sqrt_s;
    if (!(par.bias_correlation_s > 0.0) && sw.bias_instability)
      throw std::invalid_argument("TestBedSimulator: bias correlation time must be > 0");

    // Accelerometer axes: x' = cos m x + sin m y + cxy y ; y' = -sin(m+b) x + cos(m+b) y + cyx x.
    const double mis = unit.misalign_rad, ata = unit.axis_to_axis_rad;
    m00 = std::cos(mis);
    m01 = std::sin(mis) + unit.cross_xy_frac;
    m10 = -std::sin(mis + ata) + unit.cross_yx_frac;
    m11 = std::cos(mis + ata);
    tilt_c_roll = std::cos(unit.tilt_roll_rad);
    tilt_s_roll = std::sin(unit.tilt_roll_rad);
    tilt_c_pitch = std::cos(unit.tilt_pitch_rad);
    tilt_s_pitch = std::sin(unit.tilt_pitch_rad);
    vnom_acc = A.supply_nominal_V;
    vnom_gyro = G.supply_nominal_V;
    max_count = static_cast<double>(cfg.adc.max_count());

    const TimingModel& tm = sim.timing;
    regular_interval_s = tm.mean_interval_s;
    if (sw.timing_gaps && tm.gap_probability > 0.0) {
      // Keep the overall mean at mean_interval_s (the report's measured average includes the gaps).
      regular_interval_s = (tm.mean_interval_s - tm.gap_probability * tm.gap_interval_s) / (1.0 - tm.gap_probability);
      if (!(regular_interval_s > tm.jitter_max_s))
        throw std::invalid_argument("TestBedSimulator: gaps too frequent for the mean interval");
    }
    ripple_phase0 = kTwoPi * rng_supply.uniform();

    layout.channels = {{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}};
    if (G.temperature_sensor) {
      has_temp = true;
      idx_temp = layout.channels.size();
      layout.channels.push_back({"gyro_temp_counts", Unit::counts});
    }
    n_adc = layout.channels.size();
    if (sw.supply_ripple) {
      has_supply = true;
      idx_supply = layout.channels.size();
      layout.channels.push_back({"supply_V", Unit::V});
    }
    if (info.profile.empty()) info.profile = cfg.name;
    if (info.rate_hz <= 0.0) info.rate_hz = 1.0 / tm.mean_interval_s;
    if (info.device.empty()) info.device = "sim:" + traj->name() + " seed=" + std::to_string(sim.seed);
    info.extra.emplace_back("sim_unit", std::to_string(sim.unit_index));
    std::string on;
    for (const std::string& n : ErrorSwitches::names())
      if (sw.get(n)) on += (on.empty() ? "" : ",") + n;
    info.extra.emplace_back("sim_errors", on.empty() ? "none" : on);
    info.extra.emplace_back("adc_bits", std::to_string(cfg.adc.bits));
  }

  double next_interval() {
    const TimingModel& tm = sim.timing;
    double dt = regular_interval_s;
    if (sw.timing_jitter || sw.timing_gaps) {
      const double ug = rng_timing.uniform();  // both drawn always: one switch leaves the other's numbers
      const double uj = rng_timing.uniform_pm1();
      if (sw.timing_gaps && ug < tm.gap_probability) dt = tm.gap_interval_s;
      if (sw.timing_jitter) dt += tm.jitter_max_s * uj;
    }
    return dt;
  }

  /// Deterministic sensor outputs (V) at one truth state, supply without ripple.
  void inputs(const TruthState& tr, double temp_K, double out[3]) const {
    // Attitude: heading, trajectory pitch/roll plus board tilt.
    if (tr.heading_rad != last_psi) {
      last_psi = tr.heading_rad;
      last_cpsi = std::cos(last_psi);
      last_spsi = std::sin(last_psi);
    }
    const double cpsi = last_cpsi, spsi = last_spsi;
    double cth = tilt_c_pitch, sth = tilt_s_pitch, cph = tilt_c_roll, sph = tilt_s_roll;
    if (tr.pitch_rad != 0.0 || tr.roll_rad != 0.0) {
      const double th = tr.pitch_rad + unit.tilt_pitch_rad, ph = tr.roll_rad + unit.tilt_roll_rad;
      cth = std::cos(th);
      sth = std::sin(th);
      cph = std::cos(ph);
      sph = std::sin(ph);
    }
    // f_ib_b = R_bn (a_n - g_n), g_n = (0, 0, +g) with z down; R_nb = Rz(psi) Ry(theta) Rx(phi).
    const double fnx = tr.a_nb_n.x(), fny = tr.a_nb_n.y(), fnz = tr.a_nb_n.z() - units::kStandardGravity;
    const double f1x = cpsi * fnx + spsi * fny, f1y = -spsi * fnx + cpsi * fny, f1z = fnz;
    const double f2x = cth * f1x - sth * f1z, f2y = f1y, f2z = sth * f1x + cth * f1z;
    const double fbx = f2x, fby = cph * f2y + sph * f2z, fbz = -sph * f2y + cph * f2z;
    // Gyro: body z rate (Euler-rate kinematics) plus linear-acceleration sensitivity.
    double wz = tr.yaw_rate_radps * cth * cph - tr.pitch_rate_radps * sph;
    if (unit.gyro_g_sens_si != 0.0)
      wz += unit.gyro_g_sens_si * (unit.gyro_g_dir[0] * fbx + unit.gyro_g_dir[1] * fby +
                                   unit.gyro_g_dir[2] * (fbz + units::kStandardGravity));
    double in[3] = {m00 * fbx + m01 * fby, m10 * fbx + m11 * fby, wz};
    const ChannelDraw* d[3] = {&unit.acc_x, &unit.acc_y, &unit.gyro};
    const double dT = temp_K - sensor::kDatasheetReferenceK;
    for (int i = 0; i < 3; ++i) {
      const ChannelDraw& c = *d[i];
      double x = in[i];
      if (c.nonlinearity_frac_fs != 0.0 && c.range_si > 0.0) {
        // Cubic deviation orthogonal to the best-fit line on [-FS, FS], peak |nl| * FS at the ends.
        const double u = x / c.range_si;
        x += c.nonlinearity_frac_fs * c.range_si * (u * u * u - 0.6 * u) / 0.4;
      }
      double S = c.sensitivity_V_per_si * (1.0 + c.sensitivity_tempco_per_K * dT);
      double Z = c.zero_V + c.zero_tempco_V_per_K * dT;
      if (i < 2) {
        if (cfg.accelerometer.ratiometric) {
          const double r = cfg.supply_V / vnom_acc;
          S *= r;
          Z *= r;
        }
      } else {
        const sensor::AnalogSensorProfile& G = cfg.gyroscope;
        const double dv = cfg.supply_V - vnom_gyro;
        if (dv != 0.0) {
          Z += c.sensitivity_V_per_si * sensor::or_zero(G.null_supply_si_per_V) * dv;
          S *= 1.0 + sensor::or_zero(G.sensitivity_supply_frac_per_V) * dv;
        }
      }
      out[i] = Z + S * x;
    }
  }

  /// Output change per volt of supply (V/V) of channel i with deterministic output v (V).
  double supply_slope(int i, double v, const TruthState&) const {
    if (i < 2) return cfg.accelerometer.ratiometric ? v / cfg.supply_V : 0.0;
    return unit.gyro.sensitivity_V_per_si * sensor::or_zero(cfg.gyroscope.null_supply_si_per_V);
  }

  static void foh(ChanState& c, double u, double h, double tau_s, double alpha) {
    // Exact first-order response to an input linear between the (sub)samples.
    const double s = (u - c.u_prev) / h;
    c.y = u - tau_s * s + (c.y - c.u_prev + tau_s * s) * alpha;
    c.u_prev = u;
  }

  double counts(double v, double vref, bool& clipped) const {
    double c = v / vref * max_count;
    if (sw.adc_quantisation) c = std::floor(c + 0.5);
    if (sw.adc_clipping) {
      if (c < 0.0) {
        c = 0.0;
        clipped = true;
      } else if (c > max_count) {
        c = max_count;
        clipped = true;
      }
    }
    return c;
  }

  bool step(Frame& out) {
    if (sim.max_frames >= 0 && frames >= sim.max_frames) return false;
    double dt = 0.0;
    double t = 0.0;
    if (started) {
      dt = next_interval();
      t = t_s + dt;
    }
    if (t > end_s) return false;
    const double t_prev = t_s;
    truth = traj->at(t);
    T_K = sw.temperature ? par.temperature.at(t) : sensor::kDatasheetReferenceK;
    double u[3];
    inputs(truth, T_K, u);

    if (!started) {
      // Powered long before the first sample: the filter is settled, the noise states stationary.
      for (int i = 0; i < 3; ++i) {
        ch[i].y = ch[i].u_prev = u[i];
        ch[i].x = sw.white_noise ? sigma_white[i] * rng_noise[i].normal() : 0.0;
        ch[i].b = sw.bias_instability ? sigma_bias[i] * rng_bias[i].normal() : 0.0;
        ch[i].w = 0.0;
      }
      started = true;
    } else {
      const double a_acc = e_rc[0](dt), a_gyro = e_rc[1](dt);
      const double alpha[3] = {a_acc, a_acc, a_gyro};
      if (sw.output_filter) {
        const int S = par.filter_substeps;
        if (S > 1) {
          const double h = dt / S;
          for (int k = 1; k < S; ++k) {
            const double tk = t_prev + h * k;
            const TruthState trk = traj->at(tk);
            double uk[3];
            inputs(trk, sw.temperature ? par.temperature.at(tk) : sensor::kDatasheetReferenceK, uk);
            for (int i = 0; i < 3; ++i) foh(ch[i], uk[i], h, tau[i], std::exp(-h / tau[i]));
          }
          for (int i = 0; i < 3; ++i) foh(ch[i], u[i], h, tau[i], std::exp(-h / tau[i]));
        } else {
          for (int i = 0; i < 3; ++i) foh(ch[i], u[i], dt, tau[i], alpha[i]);
        }
      } else {
        for (int i = 0; i < 3; ++i) ch[i].y = ch[i].u_prev = u[i];
      }
      if (sw.white_noise) {
        for (int i = 0; i < 3; ++i) {
          const double n = rng_noise[i].normal();
          if (sw.output_filter) {
            // Ornstein-Uhlenbeck exact step: stationary variance sigma^2 = density^2 pi fc / 2.
            ch[i].x = alpha[i] * ch[i].x + sigma_white[i] * std::sqrt(1.0 - alpha[i] * alpha[i]) * n;
          } else {
            ch[i].x = sigma_white[i] * n;
          }
        }
      }
      if (sw.bias_instability) {
        const double beta = e_gm(dt);
        const double g = std::sqrt(1.0 - beta * beta);
        for (int i = 0; i < 3; ++i) ch[i].b = beta * ch[i].b + sigma_bias[i] * g * rng_bias[i].normal();
      }
      if (sw.random_walk) {
        const double sq = std::sqrt(dt);
        for (int i = 0; i < 3; ++i) ch[i].w += q_walk[i] * sq * rng_walk[i].normal();
      }
    }
    t_s = t;

    // Supply at the sample instant.
    double ripple_raw = 0.0;
    Vs = cfg.supply_V;
    const double wr = kTwoPi * par.ripple_frequency_hz;
    double ripple_sin = 0.0, ripple_cos = 1.0;
    if (sw.supply_ripple) {
      const double ph = wr * t + ripple_phase0;
      ripple_sin = std::sin(ph);
      ripple_cos = std::cos(ph);
      ripple_raw = par.ripple_amplitude_V * ripple_sin;
      Vs = cfg.supply_V + ripple_raw + par.supply_noise_V * rng_supply.normal();
    }
    const double vref = (sw.supply_ripple && par.adc_ratiometric) ? cfg.adc.vref_V * Vs / cfg.supply_V : cfg.adc.vref_V;

    out.t_ns = seconds_to_ns(t);
    out.saturated = 0;
    for (int i = 0; i < 3; ++i) {
      double v = ch[i].y + ch[i].x + ch[i].b + ch[i].w;
      if (sw.supply_ripple) {
        // sin(a - lag) = sin a cos lag - cos a sin lag: one sin/cos pair per frame for all channels.
        const double rf = sw.output_filter ? par.ripple_amplitude_V * ripple_gain[i] *
                                                 (ripple_sin * ripple_cos_lag[i] - ripple_cos * ripple_sin_lag[i])
                                           : ripple_raw;
        v += supply_slope(i, ch[i].y, truth) * rf;
      }
      if (sw.noise_spikes) {
        const double us = rng_spike.uniform();
        if (us < par.spike_probability) {
          // Magnitude uniform in [lo, hi], sign from the same draw's position in [0, p).
          const double m = spike_lo[i] + (spike_hi[i] - spike_lo[i]) * rng_spike.uniform();
          v += (us < 0.5 * par.spike_probability) ? m : -m;
        }
      }
      bool clipped = false;
      if (sw.adc_clipping) {
        if (v < swing_lo[i]) {
          v = swing_lo[i];
          clipped = true;
        } else if (v > swing_hi[i]) {
          v = swing_hi[i];
          clipped = true;
        }
      }
      out.value[static_cast<std::size_t>(i)] = counts(v, vref, clipped);
      if (clipped) out.saturated |= 1U << i;
    }
    if (has_temp) {
      const sensor::TemperatureSensor& ts = *cfg.gyroscope.temperature_sensor;
      double v = ts.V_at_ref + ts.scale_V_per_K * (T_K - ts.T_ref_K);
      if (sw.white_noise) v += par.temp_pin_noise_V * rng_temp.normal();
      bool clipped = false;
      out.value[idx_temp] = counts(v, vref, clipped);
      if (clipped) out.saturated |= 1U << idx_temp;
    }
    if (has_supply) out.value[idx_supply] = Vs;
    ++frames;
    return true;
  }
};

TestBedSimulator::TestBedSimulator(const sensor::TestBedConfig& cfg, std::shared_ptr<const Trajectory> trajectory,
                                   const SimConfig& sim, RecordingInfo info)
    : impl_(std::make_unique<Impl>(cfg, std::move(trajectory), sim, std::move(info))) {}
TestBedSimulator::~TestBedSimulator() = default;

const Layout& TestBedSimulator::layout() const { return impl_->layout; }
const RecordingInfo& TestBedSimulator::info() const { return impl_->info; }
bool TestBedSimulator::next(Frame& out) { return impl_->step(out); }
const TruthState& TestBedSimulator::truth() const { return impl_->truth; }
double TestBedSimulator::temperature_K() const { return impl_->T_K; }
double TestBedSimulator::supply_V() const { return impl_->Vs; }
const UnitDraw& TestBedSimulator::unit() const { return impl_->unit; }
double TestBedSimulator::accel_bandwidth_hz() const { return impl_->fc[0]; }
double TestBedSimulator::gyro_bandwidth_hz() const { return impl_->fc[2]; }
std::size_t TestBedSimulator::adc_channels() const { return impl_->n_adc; }

double TestBedSimulator::white_sigma_V(int channel) const {
  if (channel < 0 || channel > 2) throw std::invalid_argument("white_sigma_V: channel 0..2");
  return impl_->sigma_white[channel];
}

std::size_t TestBedSimulator::generate(std::size_t n, Frame* out, TruthState* truth) {
  std::size_t k = 0;
  for (; k < n; ++k) {
    if (!impl_->step(out[k])) break;
    if (truth) truth[k] = impl_->truth;
  }
  return k;
}

std::size_t TestBedSimulator::generate(std::size_t n,
                                       const std::function<bool(const Frame&, const TruthState&)>& cb) {
  Frame f;
  std::size_t k = 0;
  while (k < n && impl_->step(f)) {
    ++k;
    if (!cb(f, impl_->truth)) break;
  }
  return k;
}

double volts_to_counts(double v, const sensor::AdcConfig& adc, bool quantise, bool clip, bool* clipped) {
  const double mx = static_cast<double>(adc.max_count());
  double c = v / adc.vref_V * mx;
  if (quantise) c = std::floor(c + 0.5);
  bool cl = false;
  if (clip) {
    if (c < 0.0) {
      c = 0.0;
      cl = true;
    } else if (c > mx) {
      c = mx;
      cl = true;
    }
  }
  if (clipped) *clipped = cl;
  return c;
}

std::size_t expected_frames(double duration_s, double mean_s) {
  if (!(duration_s >= 0.0) || !(mean_s > 0.0)) return 0;
  return static_cast<std::size_t>(std::floor(duration_s / mean_s)) + 1;
}

}  // namespace memsnav::sim
