#include "memsnav/nav/pdr.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "memsnav/core/time.hpp"

namespace memsnav::nav {

double weinberg_step_length(double k, double a_max_mps2, double a_min_mps2) {
  const double range = a_max_mps2 - a_min_mps2;
  return range > 0.0 ? k * std::pow(range, 0.25) : 0.0;
}

double calibrate_weinberg_k(double distance_m, const std::vector<double>& step_ranges_mps2) {
  if (!(distance_m > 0.0) || !std::isfinite(distance_m))
    throw std::invalid_argument("calibrate_weinberg_k: the walk's length must be > 0 m");
  double sum = 0.0;
  for (double r : step_ranges_mps2)
    if (r > 0.0 && std::isfinite(r)) sum += std::pow(r, 0.25);
  if (!(sum > 0.0)) throw std::invalid_argument("calibrate_weinberg_k: no step with a positive acceleration range");
  return distance_m / sum;
}

PdrNavigator::PdrNavigator(const NavConfig& config) : cfg_(config) { reset(NavInit{}); }

void PdrNavigator::reset(const NavInit& init) {
  st_ = NavState{};
  st_.t_ns = init.t_ns;
  st_.p_nb_n = init.p_nb_n;
  st_.psi_nb = init.psi_nb;
  det_.reset();
  steps_.clear();
  three_d_ = signalled_ = button_ = false;
  f_lp_.setZero();
  m_mean_ = a_max_ = a_min_ = a_prev_ = a_prev2_ = w_prev_ = 0.0;
  armed_ = true;
  b_g_ = 0.0;
  // The calibration in force removed the bias to within about 0.3 deg/s (1 sigma).
  p_bg_ = 5e-3 * 5e-3;
  last_step_ns_ = 0;
}

void PdrNavigator::still_start(std::int64_t /*t_ns*/) {
  st_.still = true;
  signalled_ = true;
}

void PdrNavigator::still_end(std::int64_t /*t_ns*/) { st_.still = signalled_ = button_ = false; }

bool PdrNavigator::recalibrate() {
  st_.still = true;
  button_ = true;
  return true;
}

double PdrNavigator::yaw_rate(const ImuSample& s) const {
  if (!three_d_) return s.w_ib_b.z();
  const double n = f_lp_.norm();
  if (!(n > 0.0)) return s.w_ib_b.z();
  return s.w_ib_b.dot(-f_lp_ / n);  // rate about the down direction, clockwise positive
}

void PdrNavigator::detect_step(const ImuSample& s, double dt) {
  const double m = three_d_ ? s.f_ib_b.norm() : s.f_ib_b.x();
  const double alpha = std::min(1.0, dt / kMeanTau_s);
  m_mean_ += alpha * (m - m_mean_);
  const double a = m - m_mean_;
  a_max_ = std::max(a_max_, a);
  a_min_ = std::min(a_min_, a);
  if (a < 0.0) armed_ = true;
  // a_prev_ is a local maximum: above a_prev2_ and not below a.
  const bool peak = a_prev_ > a_prev2_ && a_prev_ >= a && a_prev_ > cfg_.pdr.peak_mps2;
  const double since = dt_seconds(last_step_ns_, s.t_ns);
  if (peak && armed_ && !st_.still && (steps_.empty() || since >= cfg_.pdr.min_step_s)) {
    Step k;
    k.t_ns = s.t_ns;
    k.a_max_mps2 = a_max_;
    k.a_min_mps2 = a_min_;
    k.length_m = weinberg_step_length(cfg_.pdr.weinberg_k, a_max_, a_min_);
    k.psi_nb = st_.psi_nb;
    const double interval = steps_.empty() ? 0.0 : since;
    st_.p_nb_n.x() += k.length_m * std::cos(st_.psi_nb);
    st_.p_nb_n.y() += k.length_m * std::sin(st_.psi_nb);
    const double speed = interval > 0.0 ? k.length_m / interval : 0.0;
    st_.v_nb_n = Eigen::Vector3d(speed * std::cos(st_.psi_nb), speed * std::sin(st_.psi_nb), 0.0);
    steps_.push_back(k);
    last_step_ns_ = s.t_ns;
    armed_ = false;
    a_max_ = a_min_ = a;
  }
  a_prev2_ = a_prev_;
  a_prev_ = a;
}

void PdrNavigator::push(const ImuSample& s) {
  if (st_.samples > 0 && s.t_ns <= st_.t_ns)
    throw std::invalid_argument("pdr navigator: time does not increase (" + std::to_string(s.t_ns) + " ns after " +
                                std::to_string(st_.t_ns) + " ns)");
  if (st_.samples == 0) {
    three_d_ = s.has(kAccZ | kGyroX | kGyroY);
    f_lp_ = s.f_ib_b;
    m_mean_ = three_d_ ? s.f_ib_b.norm() : s.f_ib_b.x();
    st_.t_ns = s.t_ns;
    w_prev_ = yaw_rate(s);
    st_.samples = 1;
    return;
  }
  const double dt = dt_seconds(st_.t_ns, s.t_ns);
  f_lp_ += std::min(1.0, dt / kMeanTau_s) * (s.f_ib_b - f_lp_);
  if (!det_) {
    const double rate = cfg_.rate_hz > 0.0 ? cfg_.rate_hz : 1.0 / dt;
    det_.emplace(cfg_.detector, cfg_.noise, cfg_.gravity_mps2, rate, s.present);
  }
  ImuSample c = s;
  c.w_ib_b.z() -= three_d_ ? 0.0 : b_g_;
  const ZvDecision d = det_->push(c);
  if (!signalled_) {
    if (button_) {
      if (d.valid && !d.still) st_.still = button_ = false;
    } else {
      st_.still = d.valid && d.still;
    }
  }
  const double w = yaw_rate(s);
  p_bg_ += cfg_.noise.gyroscope_random_walk * cfg_.noise.gyroscope_random_walk * dt;
  if (st_.still) {
    // At rest the yaw rate is the bias: scalar Kalman update with the gyro's per-sample noise.
    const double r = cfg_.noise.gyroscope_noise_density * cfg_.noise.gyroscope_noise_density / dt;
    const double k = p_bg_ / (p_bg_ + r);
    b_g_ += k * (w - b_g_);
    p_bg_ *= 1.0 - k;
    st_.v_nb_n.setZero();
  } else {
    st_.psi_nb += 0.5 * ((w_prev_ - b_g_) + (w - b_g_)) * dt;
  }
  w_prev_ = w;
  detect_step(s, dt);
  st_.t_ns = s.t_ns;
  ++st_.samples;
}

NavState PdrNavigator::state() const { return st_; }

}  // namespace memsnav::nav
