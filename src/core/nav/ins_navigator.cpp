#include "memsnav/nav/ins_navigator.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "memsnav/nav/aiding.hpp"

namespace memsnav::nav {

namespace {

ImuNoise floored(const ImuNoise& n, const ImuNoise& f) {
  ImuNoise o;
  o.accelerometer_noise_density = std::max(n.accelerometer_noise_density, f.accelerometer_noise_density);
  o.accelerometer_random_walk = std::max(n.accelerometer_random_walk, f.accelerometer_random_walk);
  o.gyroscope_noise_density = std::max(n.gyroscope_noise_density, f.gyroscope_noise_density);
  o.gyroscope_random_walk = std::max(n.gyroscope_random_walk, f.gyroscope_random_walk);
  return o;
}

// The foot-mounted detector normalisation when the configuration leaves it at 0 (docs/nav_ins.md).
NavConfig foot_defaults(NavConfig c) {
  if (c.detector.sigma_a_mps2 == 0.0) c.detector.sigma_a_mps2 = 0.01;
  if (c.detector.sigma_w_radps == 0.0) c.detector.sigma_w_radps = 1.745e-3;
  return c;
}

}  // namespace

InsNavigator::InsNavigator(const NavConfig& config, Mode mode)
    : cfg_(foot_defaults(config)),
      mode_(mode),
      eskf_(floored(config.noise, config.process_floor), config.gravity_mps2),
      aligner_(config.align_s) {
  if (cfg_.align_gyro_bias != "auto" && cfg_.align_gyro_bias != "window" && cfg_.align_gyro_bias != "zero")
    throw std::invalid_argument("align_gyro_bias must be auto, window or zero (not '" + cfg_.align_gyro_bias + "')");
  if (!(cfg_.gyro_bias_sigma_radps >= 0.0)) throw std::invalid_argument("gyro_bias_sigma_radps must be >= 0");
  // Foot-mounted (zupt-ins): the initial gyro bias is 0 with a calibrated IMU's sigma. The alignment
  // window of a person standing holds sway (PyShoe: window means up to 0.04 rad/s, the heading then
  // drifting 2 deg/s): taking it as the bias cost 0.010 m of mean ARMSE on the 28 trials and 0.24 m of
  // horizontal return-to-start on the x-io loop (docs/nav_ins.md).
  if (cfg_.smoother != "none" && cfg_.smoother != "rts")
    throw std::invalid_argument("smoother must be none or rts (not '" + cfg_.smoother + "')");
  smoothing_ = cfg_.smoother == "rts";
  window_gyro_bias_ = cfg_.align_gyro_bias == "window" || (cfg_.align_gyro_bias == "auto" && mode_ == Mode::free);
  if (cfg_.gyro_bias_sigma_radps > 0.0)
    sigmas_.gyro_bias_radps = cfg_.gyro_bias_sigma_radps;
  else if (mode_ == Mode::zupt)
    sigmas_.gyro_bias_radps = 1.0e-4;
  // Reject a bad detector configuration now rather than after the alignment window (both modes run
  // the detector: "ins" only reports it).
  ZeroVelocityDetector(cfg_.detector, cfg_.noise, cfg_.gravity_mps2, cfg_.rate_hz > 0.0 ? cfg_.rate_hz : 100.0,
                         kImuAxes);
  reset(NavInit{});
}

void InsNavigator::reset(const NavInit& init) {
  init_ = init;
  aligner_ = ins::Aligner(cfg_.align_s);
  align_result_ = ins::Alignment{};
  detector_.reset();
  rts_.clear();
  det_ = ZvDecision{};
  aligned_ = external_still_ = recalibrate_pending_ = fixes_seen_ = false;
  clip_guard_ = saturation::ClipGuard{};
  still_ = true;
  t_ns_ = init.t_ns;
  samples_ = zupts_ = 0;
  zupt_v3_ = 0.0;
  ins::InsState x;
  x.t_ns = init.t_ns;
  x.p_nb_n = init.p_nb_n;
  x.v_nb_n = init.v_nb_n;
  x.q_nb = ins::quaternion_from_euler(0.0, 0.0, init.psi_nb);
  x.P = ins::initial_covariance(sigmas_);
  eskf_.initialize(x);
}

void InsNavigator::finish_alignment(const ImuSample& s) {
  align_result_ = aligner_.result(init_.psi_nb);
  ins::InsState x = eskf_.state();
  x.q_nb = align_result_.q_nb;
  x.b_g = window_gyro_bias_ ? align_result_.gyro_bias_b : Eigen::Vector3d::Zero();
  x.b_a.setZero();
  x.v_nb_n = init_.v_nb_n;
  x.P = ins::initial_covariance(sigmas_);
  eskf_.initialize(x);
  eskf_.propagate(s);  // opens the first interval
  const double rate = cfg_.rate_hz > 0.0 ? cfg_.rate_hz : align_result_.rate_hz;
  detector_.emplace(cfg_.detector, cfg_.noise, cfg_.gravity_mps2, rate, kImuAxes);
  window_s_ = static_cast<double>(cfg_.detector.window) / rate;
  aligned_ = true;
}

void InsNavigator::still_update(const ImuSample& s) {
  auto& x = eskf_.state();
  if (recalibrate_pending_) {
    const ins::ErrorCov p0 = ins::initial_covariance(sigmas_);
    x.P.middleRows<6>(ins::kAccBias).setZero();
    x.P.middleCols<6>(ins::kAccBias).setZero();
    x.P.block<6, 6>(ins::kAccBias, ins::kAccBias) = p0.block<6, 6>(ins::kAccBias, ins::kAccBias);
    recalibrate_pending_ = false;
  }
  const double v = x.v_nb_n.norm();  // the velocity this update meets (nav/zupt_tuning.hpp)
  zupt_v3_ += v * v * v;
  eskf_.update(ins::zupt_zaru_update(x, s.w_ib_b, cfg_.aiding.zupt_sigma_mps, cfg_.aiding.foot_zaru_sigma_radps));
  ++zupts_;
}

void InsNavigator::push(const ImuSample& s) {
  if (samples_ > 0 && s.t_ns <= t_ns_)
    throw std::invalid_argument(std::string(name()) + " navigator: time does not increase (" +
                                std::to_string(s.t_ns) + " ns after " + std::to_string(t_ns_) + " ns)");
  const double dt = samples_ > 0 ? static_cast<double>(s.t_ns - t_ns_) * 1e-9 : 0.0;
  t_ns_ = s.t_ns;
  ++samples_;
  if (!aligned_) {
    eskf_.state().t_ns = s.t_ns;
    if (aligner_.push(s) && aligner_.samples() >= 2) finish_alignment(s);
    still_ = true;
    return;
  }
  if (smoothing_) rts_.corrected(eskf_.state());  // the previous sample's posterior, fixes included
  const bool propagated = eskf_.propagate(s);
  w_last_b_ = s.w_ib_b;
  // Clipped samples (nav/saturation.hpp): the covariance grows by what the clipping may hide, and no
  // stance is declared from a window that holds one.
  saturation::note(clip_guard_, s);
  if (const auto infl = saturation::inflation(s, dt, cfg_.saturation); infl.any())
    saturation::inflate(eskf_.state().P, eskf_.state().q_nb, infl);
  if (smoothing_ && propagated) rts_.predicted(eskf_.last_transition(), eskf_.state());
  det_ = detector_->push(s);
  const bool detected =
      mode_ == Mode::zupt && det_.still && saturation::zupt_allowed(clip_guard_, s.t_ns, window_s_, cfg_.saturation);
  still_ = detected || external_still_;
  if (still_) still_update(s);
}

NavState InsNavigator::state() const {
  NavState st = state_without_covariance();
  st.P = Eigen::MatrixXd(eskf_.state().P);
  return st;
}

NavState InsNavigator::state_without_covariance() const {
  const auto& x = eskf_.state();
  NavState st;
  st.t_ns = t_ns_;
  st.p_nb_n = x.p_nb_n;
  st.v_nb_n = x.v_nb_n;
  st.q_nb = x.q_nb;
  st.psi_nb = ins::yaw_of(x.q_nb);
  st.still = still_;
  st.samples = samples_;
  if (det_.valid) {
    st.zv_statistic = det_.statistic;
    st.zv_threshold = det_.threshold;
  }
  return st;
}

std::vector<NavState> InsNavigator::smoothed_track() const {
  std::vector<NavState> out;
  if (!smoothing_ || rts_.empty()) return out;
  const std::vector<ins::NominalState> sm = rts_.smooth(eskf_.state());
  out.reserve(sm.size());
  for (const auto& x : sm) {
    NavState st;
    st.t_ns = x.t_ns;
    st.p_nb_n = x.p_nb_n;
    st.v_nb_n = x.v_nb_n;
    st.q_nb = x.q_nb;
    st.psi_nb = ins::yaw_of(x.q_nb);
    out.push_back(st);
  }
  return out;
}

void InsNavigator::still_start(std::int64_t /*t_ns*/) { external_still_ = true; }
void InsNavigator::still_end(std::int64_t /*t_ns*/) { external_still_ = false; }

bool InsNavigator::recalibrate() {
  recalibrate_pending_ = true;
  return true;
}

bool InsNavigator::fix(const PositionFix& f) {
  if (!aligned_) return true;
  auto& x = eskf_.state();
  if (!fixes_seen_ && !align_result_.heading_from_magnetometer) aiding::open_heading(x, cfg_.aiding.fix_heading_sigma_rad);
  fixes_seen_ = true;
  if (const auto u = aiding::position_fix_update(x, f, cfg_.aiding)) eskf_.update(*u);
  if (f.v_nb_n)
    if (const auto u = aiding::velocity_fix_update(x, f, w_last_b_, cfg_.aiding)) eskf_.update(*u);
  return true;
}

}  // namespace memsnav::nav
