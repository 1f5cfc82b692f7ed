#include "memsnav/nav/planar_ekf.hpp"

#include <algorithm>
#include <deque>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::nav::planar {

namespace {

using MatM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMeas, kMaxMeas>;
using MatHM = Eigen::Matrix<double, Eigen::Dynamic, kStates, 0, kMaxMeas, kStates>;
using MatKM = Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMaxMeas>;
using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeas, 1>;

void check_dim(const Update& u) {
  if (u.m < 1 || u.m > kMaxMeas) throw std::invalid_argument("planar update: dimension out of 1..3");
}

Eigen::Matrix2d rot(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}

}  // namespace

State initial_state(const NavInit& init, const InitialSigma& s) {
  State x;
  x.t_ns = init.t_ns;
  x.p_nb_n = init.p_nb_n.head<2>();
  x.v_nb_n = init.v_nb_n.head<2>();
  x.psi_nb = init.psi_nb;
  x.P.setZero();
  x.P.diagonal().segment<2>(kPos).setConstant(s.p_m * s.p_m);
  x.P.diagonal().segment<2>(kVel).setConstant(s.v_mps * s.v_mps);
  x.P(kHead, kHead) = s.psi_rad * s.psi_rad;
  x.P.diagonal().segment<2>(kAccBias).setConstant(s.b_a_mps2 * s.b_a_mps2);
  x.P(kGyroBias, kGyroBias) = s.b_g_radps * s.b_g_radps;
  return x;
}

void propagate(State& x, const Eigen::Vector2d& f_ib_b, double w_z, double dt, const ImuNoise& noise,
               bool hold_heading) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("planar propagate: dt must be > 0");
  const double w = hold_heading ? 0.0 : w_z - x.b_g;
  const double psi_mid = x.psi_nb + 0.5 * w * dt;
  const Eigen::Matrix2d R = rot(psi_mid);
  const Eigen::Vector2d a_n = R * (f_ib_b - x.b_a);
  // Nominal: heading and velocity by the midpoint rule, position by the trapezoid on velocity.
  const Eigen::Vector2d v1 = x.v_nb_n + a_n * dt;
  x.p_nb_n += 0.5 * (x.v_nb_n + v1) * dt;
  x.v_nb_n = v1;
  x.psi_nb += w * dt;

  ErrorCov F = ErrorCov::Zero();
  F.block<2, 2>(kPos, kVel).setIdentity();
  F(kVel, kHead) = -a_n.y();
  F(kVel + 1, kHead) = a_n.x();
  F.block<2, 2>(kVel, kAccBias) = -R;
  if (!hold_heading) F(kHead, kGyroBias) = -1.0;
  const ErrorCov Fdt = F * dt;
  const ErrorCov Phi = ErrorCov::Identity() + Fdt + 0.5 * Fdt * Fdt;
  // Continuous white noise, resolved in n for the velocity (R n_a is isotropic: R R' = I).
  ErrorCov Qc = ErrorCov::Zero();
  const double qa = noise.accelerometer_noise_density * noise.accelerometer_noise_density;
  Qc(kVel, kVel) = qa;
  Qc(kVel + 1, kVel + 1) = qa;
  if (!hold_heading) Qc(kHead, kHead) = noise.gyroscope_noise_density * noise.gyroscope_noise_density;
  const double qba = noise.accelerometer_random_walk * noise.accelerometer_random_walk;
  Qc(kAccBias, kAccBias) = qba;
  Qc(kAccBias + 1, kAccBias + 1) = qba;
  Qc(kGyroBias, kGyroBias) = noise.gyroscope_random_walk * noise.gyroscope_random_walk;
  const ErrorCov Qd = 0.5 * (Phi * Qc * Phi.transpose() + Qc) * dt;
  const ErrorCov P = Phi * x.P * Phi.transpose() + Qd;
  x.P = 0.5 * (P + P.transpose());
}

double nis(const State& x, const Update& u) {
  check_dim(u);
  const MatHM H = u.H.topRows(u.m);
  const MatM S = H * x.P * H.transpose() + u.R.topLeftCorner(u.m, u.m);
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("planar update: innovation covariance not positive definite");
  const VecM r = u.r.head(u.m);
  return r.dot(llt.solve(r));
}

double apply_update(State& x, const Update& u) {
  check_dim(u);
  const MatHM H = u.H.topRows(u.m);
  const MatM R = u.R.topLeftCorner(u.m, u.m);
  const VecM r = u.r.head(u.m);
  const MatKM PHt = x.P * H.transpose();
  const MatM S = H * PHt + R;
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("planar update: innovation covariance not positive definite");
  const MatKM K = llt.solve(PHt.transpose()).transpose();
  const double nis_value = r.dot(llt.solve(r));
  const ErrorVector dx = K * r;
  // Joseph form: symmetric positive semi-definite under rounding, unlike (I - K H) P.
  const ErrorCov IKH = ErrorCov::Identity() - K * H;
  const ErrorCov P = IKH * x.P * IKH.transpose() + K * R * K.transpose();
  x.P = 0.5 * (P + P.transpose());
  x.p_nb_n += dx.segment<2>(kPos);
  x.v_nb_n += dx.segment<2>(kVel);
  x.psi_nb += dx(kHead);
  x.b_a += dx.segment<2>(kAccBias);
  x.b_g += dx(kGyroBias);
  return nis_value;
}

Update zupt(const State& x, double sigma_mps) {
  Update u;
  u.m = 2;
  u.name = "zupt";
  u.r.head<2>() = -x.v_nb_n;
  u.H(0, kVel) = 1.0;
  u.H(1, kVel + 1) = 1.0;
  u.R(0, 0) = u.R(1, 1) = sigma_mps * sigma_mps;
  return u;
}

Update zaru(const State& x, double w_z, double sigma_radps) {
  Update u;
  u.m = 1;
  u.name = "zaru";
  u.r(0) = w_z - x.b_g;
  u.H(0, kGyroBias) = 1.0;
  u.R(0, 0) = sigma_radps * sigma_radps;
  return u;
}

bool symmetric_positive_definite(const ErrorCov& P) {
  if (!P.allFinite()) return false;
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(scale, 1e-300)) return false;
  return Eigen::LLT<ErrorCov>(P).info() == Eigen::Success;
}

AdcCount adc_count(const FrontEnd& fe) {
  const double vpc = fe.volts_per_count();
  return {vpc / fe.acc_sf_V_per_g.x() * units::kStandardGravity, units::dps_to_radps(vpc / fe.gyro_sf_V_per_dps.z())};
}

DetectorConfig adc_planar_detector(const FrontEnd& fe) {
  const AdcCount lsb = adc_count(fe);
  DetectorConfig d;
  d.kind = "shoe";
  d.window = 3;
  d.sigma_a_mps2 = lsb.acc_mps2;
  d.sigma_w_radps = lsb.gyro_radps;
  d.threshold = 2.0;
  return d;
}

}  // namespace memsnav::nav::planar

namespace memsnav::nav {

PlanarEkfNavigator::PlanarEkfNavigator(const NavConfig& config, const planar::InitialSigma& sigma)
    : cfg_(config), sigma0_(sigma) {
  reset(NavInit{});
}

void PlanarEkfNavigator::reset(const NavInit& init) {
  x_ = planar::initial_state(init, sigma0_);
  det_.reset();
  still_ = signalled_ = button_ = false;
  samples_ = pushed_ = updates_ = still_periods_ = 0;
  raw_.clear();
  f_win_.clear();
  caller_signals_ = false;
  pending_start_ns_.reset();
  pending_end_ns_.reset();
  f_prev_.setZero();
  w_prev_ = 0.0;
}

void PlanarEkfNavigator::begin_still(bool signalled) {
  if (!still_) ++still_periods_;
  still_ = true;
  signalled_ = signalled_ || signalled;
}

void PlanarEkfNavigator::end_still() { still_ = signalled_ = button_ = false; }

void PlanarEkfNavigator::still_start(std::int64_t t_ns) {
  caller_signals_ = true;
  pending_start_ns_ = t_ns;
  pending_end_ns_.reset();
}

void PlanarEkfNavigator::still_end(std::int64_t t_ns) {
  if (pending_start_ns_) pending_start_ns_.reset();
  else pending_end_ns_ = t_ns;
}

double PlanarEkfNavigator::gate() const { return cfg_.aiding.gate_chi2 > 0.0 ? cfg_.aiding.gate_chi2 : kZuptGate; }

bool PlanarEkfNavigator::recalibrate() {
  begin_still(false);
  button_ = true;
  return true;
}

void PlanarEkfNavigator::still_updates(const ImuSample& s) {
  const planar::Update z = planar::zupt(x_, cfg_.aiding.zupt_sigma_mps);
  // A detected stop whose zero-velocity innovation is implausible is motion the detector missed (a slow
  // start: the bias estimate would otherwise absorb the acceleration): the stop ends, no update.
  if (!signalled_ && !button_) {
    if (planar::nis(x_, z) > gate()) {
      end_still();
      return;
    }
  }
  planar::apply_update(x_, z);
  planar::apply_update(x_, planar::zaru(x_, s.w_ib_b.z(), zaru_sigma_));
  updates_ += 2;
}

namespace {

double median3(double a, double b, double c) { return std::max(std::min(a, b), std::min(std::max(a, b), c)); }

}  // namespace

void PlanarEkfNavigator::push(const ImuSample& s) {
  if (!raw_.empty() && s.t_ns <= raw_.back().t_ns)
    throw std::invalid_argument("planar-ekf navigator: time does not increase (" + std::to_string(s.t_ns) +
                                " ns after " + std::to_string(raw_.back().t_ns) + " ns)");
  raw_.push_back(s);
  ++pushed_;
  if (raw_.size() == 1) {
    process(s);
    return;
  }
  if (raw_.size() < 3) return;
  // Despiking, for the middle of three consecutive samples (one sample of delay): replaced by the
  // median of the three when it stands out of it by more than twice the detector's noise sigma.
  // Behind the report's 1 Hz capacitors at 6 Hz a real signal cannot jump for one sample and come
  // back, a spike (report Figure 41, 0.15-0.4 m/s^2) does; a smooth peak stands out by far less.
  ImuSample m = raw_[1];
  const auto despike = [](double a, double b, double c, double limit) {
    const double md = median3(a, b, c);
    return std::abs(b - md) > limit ? md : b;
  };
  const double sa = cfg_.detector.sigma_a_mps2 > 0.0 ? cfg_.detector.sigma_a_mps2 : (det_ ? det_->sigma_a_mps2() : 0.0);
  const double sw = cfg_.detector.sigma_w_radps > 0.0 ? cfg_.detector.sigma_w_radps : (det_ ? det_->sigma_w_radps() : 0.0);
  for (int a = 0; a < 2; ++a) m.f_ib_b[a] = despike(raw_[0].f_ib_b[a], raw_[1].f_ib_b[a], raw_[2].f_ib_b[a], 2.0 * sa);
  m.w_ib_b.z() = despike(raw_[0].w_ib_b.z(), raw_[1].w_ib_b.z(), raw_[2].w_ib_b.z(), 2.0 * sw);
  raw_.pop_front();
  process(m);
}

void PlanarEkfNavigator::start_detector(const ImuSample& s, double dt) {
  const double rate = cfg_.rate_hz > 0.0 ? cfg_.rate_hz : 1.0 / dt;
  DetectorConfig dc = cfg_.detector;
  noise_ = cfg_.noise;
  zaru_sigma_ = cfg_.aiding.zaru_sigma_radps;
  // Integer counts (to 1e-6 of a count: volts back to counts round) are a quantising ADC's; a simulated
  // unquantised chain gives fractional ones.
  const auto whole = [](double c) { return std::isfinite(c) && std::abs(c - std::round(c)) < 1e-6; };
  if (whole(s.acc_counts.x()) && whole(s.gyro_counts.z())) {
    // Read by an ADC: one count is the least change a reading can show (a sensor whose noise is below
    // a count reads the same count at rest and jumps a whole count when its bias wanders across a
    // boundary), so no sigma of the detector is below a count, and no white density below one count as
    // a uniform error (lsb^2 dt / 12): what a figure for the unquantised sensor (a datasheet) leaves out.
    const planar::AdcCount lsb = planar::adc_count(cfg_.front_end);
    const double sa = dc.sigma_a_mps2 > 0.0 ? dc.sigma_a_mps2 : cfg_.noise.accelerometer_noise_density * std::sqrt(rate);
    const double sw = dc.sigma_w_radps > 0.0 ? dc.sigma_w_radps : cfg_.noise.gyroscope_noise_density * std::sqrt(rate);
    dc.sigma_a_mps2 = std::max(sa, lsb.acc_mps2);
    dc.sigma_w_radps = std::max(sw, lsb.gyro_radps);
    const double q = 1.0 / (12.0 * rate);
    noise_.accelerometer_noise_density =
        std::max(noise_.accelerometer_noise_density, std::sqrt(lsb.acc_mps2 * lsb.acc_mps2 * q));
    noise_.gyroscope_noise_density = std::max(noise_.gyroscope_noise_density, std::sqrt(lsb.gyro_radps * lsb.gyro_radps * q));
    // A gyro reading at rest is within half a count of the true zero rate, uniformly.
    zaru_sigma_ = std::max(zaru_sigma_, lsb.gyro_radps / std::sqrt(12.0));
  }
  det_.emplace(dc, noise_, cfg_.gravity_mps2, rate, kPlanarAxes);
}

void PlanarEkfNavigator::process(const ImuSample& s) {
  // Caller events take effect at the first processed sample at or after their time.
  if (pending_start_ns_ && s.t_ns >= *pending_start_ns_) {
    pending_start_ns_.reset();
    begin_still(true);  // the zero-velocity updates take the velocity to zero (and correct the rest)
  }
  if (pending_end_ns_ && s.t_ns >= *pending_end_ns_) {
    pending_end_ns_.reset();
    end_still();
  }
  const Eigen::Vector2d f = s.f_ib_b.head<2>();
  const double w = s.w_ib_b.z();
  if (samples_ > 0) {
    const double dt = dt_seconds(x_.t_ns, s.t_ns);
    if (!det_) start_detector(s, dt);
    // The detector sees the sample with the filter's bias estimates removed.
    ImuSample c = s;
    c.f_ib_b.head<2>() -= x_.b_a;
    c.w_ib_b.z() -= x_.b_g;
    const ZvDecision d = det_->push(c);
    // A level unit at rest senses no horizontal specific force once the biases are removed; the
    // detector's 2-axis statistic (variance about the window mean) cannot see a constant force.
    f_win_.push_back(c.f_ib_b.head<2>().squaredNorm());
    if (f_win_.size() > det_->window()) f_win_.pop_front();
    double f2 = 0.0;
    for (double v : f_win_) f2 += v;
    f2 /= static_cast<double>(f_win_.size());
    // The margin allows for what the bias estimate's own uncertainty (3 sigma) may still hide.
    const double sa = det_->sigma_a_mps2();
    const double pba = x_.P(planar::kAccBias, planar::kAccBias) + x_.P(planar::kAccBias + 1, planar::kAccBias + 1);
    // Hysteresis: a stop is entered below four times the margin (a bias that wandered during the move
    // must not keep the unit from ever being called still again) and left above it (motion onset).
    const double margin = d.threshold * sa * sa + 9.0 * pba;
    const bool quiet = d.valid && d.still && f2 < (still_ ? margin : 4.0 * margin);
    const double speed = x_.v_nb_n.norm();
    const double speed_sigma = std::sqrt(x_.P(planar::kVel, planar::kVel) + x_.P(planar::kVel + 1, planar::kVel + 1));
    const bool detected = !caller_signals_ && quiet && speed < std::max(kSpeedGate_mps, 3.0 * speed_sigma);
    if (still_ && !signalled_ && (button_ ? (d.valid && !quiet) : !detected)) end_still();
    if (!still_ && detected) begin_still(false);
    // A detected stop whose gyro reading is implausible as the bias is a rotation the detector has not
    // seen yet (a turn's onset through the gyro's 1 Hz capacitor: the window still looks quiet): the
    // zero-angular-rate update would put the turn rate into the bias estimate and the heading would
    // carry that error through the whole turn. Tested before propagation, so the sample is integrated.
    if (still_ && !signalled_ && !button_ &&
        planar::nis(x_, planar::zaru(x_, w, zaru_sigma_)) > gate())
      end_still();
    planar::propagate(x_, 0.5 * (f_prev_ + f), still_ ? 0.0 : 0.5 * (w_prev_ + w), dt, noise_, still_);
    if (still_) still_updates(s);
  }
  x_.t_ns = s.t_ns;
  f_prev_ = f;
  w_prev_ = w;
  ++samples_;
}

NavState PlanarEkfNavigator::state() const {
  NavState st = state_without_covariance();
  st.P = Eigen::MatrixXd(x_.P);
  return st;
}

NavState PlanarEkfNavigator::state_without_covariance() const {
  NavState st;
  st.t_ns = x_.t_ns;
  st.p_nb_n = Eigen::Vector3d(x_.p_nb_n.x(), x_.p_nb_n.y(), 0.0);
  st.v_nb_n = Eigen::Vector3d(x_.v_nb_n.x(), x_.v_nb_n.y(), 0.0);
  st.psi_nb = x_.psi_nb;
  st.still = still_;
  st.samples = pushed_;
  return st;
}

}  // namespace memsnav::nav
