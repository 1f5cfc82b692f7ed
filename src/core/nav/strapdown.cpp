#include "memsnav/nav/strapdown.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "memsnav/core/time.hpp"

namespace memsnav::nav::ins {

std::optional<Increment> IncrementBuilder::push(const ImuSample& s, const Eigen::Vector3d& b_a,
                                                const Eigen::Vector3d& b_g) {
  if (!have_prev_) {
    have_prev_ = true;
    t_prev_ = s.t_ns;
    w_prev_ = s.w_ib_b;
    f_prev_ = s.f_ib_b;
    return std::nullopt;
  }
  if (s.t_ns <= t_prev_)
    throw std::invalid_argument("strapdown: time does not increase (" + std::to_string(s.t_ns) + " ns after " +
                                std::to_string(t_prev_) + " ns)");
  Increment inc;
  inc.dt = dt_seconds(t_prev_, s.t_ns);
  Eigen::Vector3d dth, dv;
  if (s.dtheta_b && s.dv_b) {
    dth = *s.dtheta_b;
    dv = *s.dv_b;
  } else {
    dth = 0.5 * (w_prev_ + s.w_ib_b) * inc.dt;
    dv = 0.5 * (f_prev_ + s.f_ib_b) * inc.dt;
  }
  dth -= b_g * inc.dt;
  dv -= b_a * inc.dt;
  inc.dtheta_b = dth;
  inc.dv_b = dv + 0.5 * dth.cross(dv);
  if (have_inc_) {
    inc.dtheta_b += (1.0 / 12.0) * dth_prev_.cross(dth);
    inc.dv_b += (1.0 / 12.0) * (dth_prev_.cross(dv) + dv_prev_.cross(dth));
  }
  dth_prev_ = dth;
  dv_prev_ = dv;
  have_inc_ = true;
  t_prev_ = s.t_ns;
  w_prev_ = s.w_ib_b;
  f_prev_ = s.f_ib_b;
  return inc;
}

Eigen::Vector3d strapdown_step(InsState& x, const Increment& inc, double g_mps2) {
  const Eigen::Vector3d dv_sf_n = x.q_nb * inc.dv_b;
  const Eigen::Vector3d dv_n = dv_sf_n + gravity_n(g_mps2) * inc.dt;
  x.p_nb_n += x.v_nb_n * inc.dt + 0.5 * dv_n * inc.dt;
  x.v_nb_n += dv_n;
  x.q_nb = (x.q_nb * rotation_vector_to_quaternion(inc.dtheta_b)).normalized();
  return dv_sf_n / inc.dt;
}

double yaw_of(const Eigen::Quaterniond& q) {
  // R(1,0) and R(0,0) of the rotation matrix, without forming it.
  const double r10 = 2.0 * (q.x() * q.y() + q.w() * q.z());
  const double r00 = 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z());
  return std::atan2(r10, r00);
}

Eigen::Quaterniond quaternion_from_euler(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .normalized();
}

bool Aligner::push(const ImuSample& s) {
  if (n_ == 0) t0_ = s.t_ns;
  t_last_ = s.t_ns;
  ++n_;
  sum_f_ += s.f_ib_b;
  sum_w_ += s.w_ib_b;
  if (s.m_b) {
    sum_m_ += *s.m_b;
    ++n_mag_;
  }
  return dt_seconds(t0_, s.t_ns) >= duration_s_;
}

Alignment Aligner::result(double yaw0) const {
  if (n_ < 2 || t_last_ <= t0_) throw std::invalid_argument("alignment: fewer than two samples in the still window");
  const double n = static_cast<double>(n_);
  Alignment a;
  a.f_mean_b = sum_f_ / n;
  a.gyro_bias_b = sum_w_ / n;
  a.gravity_measured_mps2 = a.f_mean_b.norm();
  if (!(a.gravity_measured_mps2 > 1e-3)) throw std::invalid_argument("alignment: no gravity in the still window");
  const Eigen::Vector3d& f = a.f_mean_b;
  a.roll = std::atan2(-f.y(), -f.z());
  a.pitch = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  a.yaw = yaw0;
  if (n_mag_ > 0) {
    const Eigen::Vector3d m = sum_m_ / static_cast<double>(n_mag_);
    // Level the field: R_lb = Ry(pitch) Rx(roll) (the body rotation without heading).
    const Eigen::Vector3d ml = (Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX())) *
                               m;
    if (std::hypot(ml.x(), ml.y()) > 0.0) {
      a.yaw = std::atan2(-ml.y(), ml.x());
      a.heading_from_magnetometer = true;
    }
  }
  a.q_nb = quaternion_from_euler(a.roll, a.pitch, a.yaw);
  a.rate_hz = (n - 1.0) / dt_seconds(t0_, t_last_);
  return a;
}

}  // namespace memsnav::nav::ins
