#pragma once
// A seeded, reproducible simulator of a stop-and-go 3-D motion for the 15-state filter's tests
// (test_eskf.cpp: NEES; test_rts_smoother.cpp: smoothing). Truth is the strapdown of perfect increments
// of the motion (0.5 s still, 0.6 s swing with random sinusoidal acceleration and rotation, like a foot);
// the IMU adds a random-walk bias and white noise of the ImuNoise densities to each increment (dtheta,
// dv, so the filter's Q_d = density^2 dt is exact); the filter's start is the truth plus an error drawn
// from P0 (biases estimated as 0); a ZUPT measures the true velocity plus noise of its sigma.
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "memsnav/core/units.hpp"
#include "memsnav/nav/eskf.hpp"

namespace memsnav::test {

inline nav::ImuNoise stop_and_go_noise() {
  nav::ImuNoise n;
  n.accelerometer_noise_density = 2.0e-3;
  n.accelerometer_random_walk = 2.0e-4;
  n.gyroscope_noise_density = 2.0e-4;
  n.gyroscope_random_walk = 2.0e-5;
  return n;
}

class StopAndGoSim {
 public:
  static constexpr double kStill_s = 0.5, kSwing_s = 0.6;

  StopAndGoSim(std::uint64_t seed, double rate_hz, const nav::ins::InitialSigmas& s0,
               const nav::ImuNoise& noise = stop_and_go_noise())
      : rng_(seed), noise_(noise), dt_(1.0 / rate_hz) {
    using namespace nav::ins;
    const ErrorCov P0 = initial_covariance(s0);
    truth_.q_nb = quaternion_from_euler(0.05 * u_(rng_), 0.05 * u_(rng_), units::kPi * u_(rng_));
    const ErrorCov L = P0.llt().matrixL();
    ErrorVector z;
    for (int i = 0; i < kStates; ++i) z[i] = n01_(rng_);
    const ErrorVector e0 = L * z;
    truth_.b_a = e0.segment<3>(kAccBias);
    truth_.b_g = e0.segment<3>(kGyroBias);
    est0_ = truth_;
    est0_.p_nb_n -= e0.segment<3>(kPos);
    est0_.v_nb_n -= e0.segment<3>(kVel);
    est0_.q_nb = (rotation_vector_to_quaternion(-e0.segment<3>(kAtt)) * truth_.q_nb).normalized();
    est0_.b_a.setZero();
    est0_.b_g.setZero();
    est0_.P = P0;
  }

  const nav::ImuNoise& noise() const { return noise_; }
  /// The filter's start (error state ~ N(0, P0)).
  const nav::ins::InsState& initial_estimate() const { return est0_; }
  /// The true state after the last step().
  const nav::ins::InsState& truth() const { return truth_; }
  /// Sample index of the last step() (0 for the first).
  int k() const { return k_; }
  /// Whether the motion rests at the last step() (a ZUPT applies there).
  bool still() const { return still_; }

  /// The next measured sample (the first: no interval yet, perfect rates only).
  const nav::ImuSample& step() {
    ++k_;
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const double t = k_ * dt_;
    const double tau = std::fmod(t, kStill_s + kSwing_s);
    still_ = tau < kStill_s;
    if (tau < dt_) {  // a new swing's amplitudes
      amp_a_ = Eigen::Vector3d(3.0 * u_(rng_), 3.0 * u_(rng_), 1.0 * u_(rng_));
      amp_w_ = Eigen::Vector3d(2.0 * u_(rng_), 3.0 * u_(rng_), 1.0 * u_(rng_));
    }
    const double ph = still_ ? 0.0 : std::sin(2.0 * units::kPi * (tau - kStill_s) / kSwing_s);
    const Eigen::Vector3d w_true = amp_w_ * ph;
    const Eigen::Vector3d f_true = truth_.q_nb.conjugate() * (amp_a_ * ph - nav::ins::gravity_n(units::kStandardGravity));
    nav::ImuSample perfect;
    perfect.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    perfect.w_ib_b = w_true;
    perfect.f_ib_b = f_true;
    const auto inc = truth_inc_.push(perfect, zero, zero);
    meas_ = perfect;
    if (inc) {
      // The raw (uncorrected) increments of the truth: trapezoid of the perfect rates.
      const Eigen::Vector3d dth = 0.5 * (w_prev_ + w_true) * dt_, dv = 0.5 * (f_prev_ + f_true) * dt_;
      nav::ins::strapdown_step(truth_, *inc, units::kStandardGravity);
      Eigen::Vector3d na, ng;
      for (int i = 0; i < 3; ++i) {
        na[i] = n01_(rng_);
        ng[i] = n01_(rng_);
      }
      meas_.dtheta_b = dth + truth_.b_g * dt_ + ng * noise_.gyroscope_noise_density * std::sqrt(dt_);
      meas_.dv_b = dv + truth_.b_a * dt_ + na * noise_.accelerometer_noise_density * std::sqrt(dt_);
      for (int i = 0; i < 3; ++i) {
        truth_.b_a[i] += noise_.accelerometer_random_walk * std::sqrt(dt_) * n01_(rng_);
        truth_.b_g[i] += noise_.gyroscope_random_walk * std::sqrt(dt_) * n01_(rng_);
      }
    }
    w_prev_ = w_true;
    f_prev_ = f_true;
    return meas_;
  }

  /// A ZUPT of the estimate est measuring the true velocity with white noise of sigma_mps (m/s).
  nav::ins::Update zupt(const nav::ins::InsState& est, double sigma_mps) {
    nav::ins::Update z = nav::ins::zupt_update(est, sigma_mps);
    const double a = n01_(rng_), b = n01_(rng_), c = n01_(rng_);
    z.r.head<3>() += truth_.v_nb_n + sigma_mps * Eigen::Vector3d(a, b, c);
    return z;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_;
  std::uniform_real_distribution<double> u_{-1.0, 1.0};
  nav::ImuNoise noise_;
  double dt_;
  nav::ins::InsState truth_, est0_;
  nav::ins::IncrementBuilder truth_inc_;
  nav::ImuSample meas_;
  Eigen::Vector3d amp_a_ = Eigen::Vector3d::Zero(), amp_w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_prev_ = Eigen::Vector3d::Zero(), f_prev_ = Eigen::Vector3d::Zero();
  int k_ = -1;
  bool still_ = true;
};

}  // namespace memsnav::test
