#include "memsnav/nav/zero_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "memsnav/core/time.hpp"

namespace memsnav::nav {

namespace {

constexpr AxisMask kAccAxes = kAccX | kAccY | kAccZ;
constexpr AxisMask kGyroAxes = kGyroX | kGyroY | kGyroZ;

// Defaults chosen on the foot-mounted recordings (docs/nav_ins.md, "Detector defaults").
constexpr double kShoeDefault = 3.0e5;
constexpr double kAredDefault = 1.0e4;
constexpr double kAmvDefault = 1.0e3;
constexpr double kMagDefault = 1.0e3;
constexpr double kAdaptiveFraction = 0.15;
constexpr double kAdaptiveFloor = 1.0e4;
constexpr double kAdaptiveCeiling = 3.0e7;

Eigen::Vector3d masked(const Eigen::Vector3d& v, AxisMask present, AxisMask x, AxisMask y, AxisMask z) {
  return {(present & x) ? v.x() : 0.0, (present & y) ? v.y() : 0.0, (present & z) ? v.z() : 0.0};
}

}  // namespace

DetectorKind parse_detector_kind(std::string_view name) {
  if (name == "shoe") return DetectorKind::shoe;
  if (name == "ared") return DetectorKind::ared;
  if (name == "amv") return DetectorKind::amv;
  if (name == "mag") return DetectorKind::mag;
  if (name == "adaptive") return DetectorKind::adaptive;
  if (name == "auto")
    throw std::invalid_argument(
        "zero-velocity detector 'auto' chooses its threshold from a whole recording (nav/zupt_tuning.hpp): "
        "navigate and evaluate offer it with method zupt-ins; a live or streaming run needs a causal "
        "detector (shoe, ared, amv, mag, adaptive)");
  throw std::invalid_argument("unknown zero-velocity detector '" + std::string(name) +
                              "' (shoe, ared, amv, mag, adaptive)");
}

std::string_view detector_kind_name(DetectorKind k) {
  switch (k) {
    case DetectorKind::shoe: return "shoe";
    case DetectorKind::ared: return "ared";
    case DetectorKind::amv: return "amv";
    case DetectorKind::mag: return "mag";
    case DetectorKind::adaptive: return "adaptive";
  }
  return "?";
}

double default_detector_threshold(DetectorKind k) {
  switch (k) {
    case DetectorKind::shoe: return kShoeDefault;
    case DetectorKind::ared: return kAredDefault;
    case DetectorKind::amv: return kAmvDefault;
    case DetectorKind::mag: return kMagDefault;
    case DetectorKind::adaptive: return kAdaptiveFraction;
  }
  return 0.0;
}

ZeroVelocityDetector::ZeroVelocityDetector(const DetectorConfig& c, const ImuNoise& noise, double gravity_mps2,
                                           double rate_hz, AxisMask axes)
    : kind_(parse_detector_kind(c.kind)),
      window_(c.window),
      threshold_(c.threshold > 0.0 ? c.threshold : default_detector_threshold(kind_)),
      gravity_(gravity_mps2),
      sigma_a_(c.sigma_a_mps2 > 0.0 ? c.sigma_a_mps2 : noise.accelerometer_noise_density * std::sqrt(rate_hz)),
      sigma_w_(c.sigma_w_radps > 0.0 ? c.sigma_w_radps : noise.gyroscope_noise_density * std::sqrt(rate_hz)),
      min_still_s_(c.min_still_s),
      hysteresis_(c.hysteresis),
      floor_(c.threshold_floor > 0.0 ? c.threshold_floor : kAdaptiveFloor),
      ceiling_(c.threshold_ceiling > 0.0 ? c.threshold_ceiling : kAdaptiveCeiling),
      fraction_(threshold_),
      horizon_(0),
      axes_(axes) {
  if (window_ < 2) throw std::invalid_argument("zero-velocity detector: window must be at least 2 samples");
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw std::invalid_argument("zero-velocity detector: rate must be > 0 Hz");
  if (!(sigma_a_ > 0.0) || !(sigma_w_ > 0.0) || !std::isfinite(sigma_a_) || !std::isfinite(sigma_w_))
    throw std::invalid_argument("zero-velocity detector: noise sigmas must be > 0");
  if (!(hysteresis_ >= 1.0)) throw std::invalid_argument("zero-velocity detector: hysteresis must be >= 1");
  if (min_still_s_ < 0.0) throw std::invalid_argument("zero-velocity detector: min_still_s must be >= 0");
  if (kind_ == DetectorKind::adaptive) {
    if (!(fraction_ > 0.0 && fraction_ < 1.0))
      throw std::invalid_argument("zero-velocity detector: adaptive threshold (fraction of the log range) must be in (0, 1)");
    if (!(floor_ < ceiling_)) throw std::invalid_argument("zero-velocity detector: threshold_floor must be below threshold_ceiling");
    if (!(c.adaptive_horizon_s > 0.0)) throw std::invalid_argument("zero-velocity detector: adaptive_horizon_s must be > 0");
    horizon_ = std::max<std::size_t>(window_, static_cast<std::size_t>(std::lround(c.adaptive_horizon_s * rate_hz)));
  }
  have_acc_ = (axes_ & kAccAxes) != 0;
  have_gyro_ = (axes_ & kGyroAxes) != 0;
  const bool needs_acc = kind_ != DetectorKind::ared;
  const bool needs_gyro = kind_ == DetectorKind::ared;
  if ((needs_acc && !have_acc_) || (needs_gyro && !have_gyro_) || (!have_acc_ && !have_gyro_))
    throw std::invalid_argument("zero-velocity detector '" + c.kind + "': the axes lack the sensor it needs");
  acc3_ = (axes_ & kAccAxes) == kAccAxes;
  acc_.assign(window_, Eigen::Vector3d::Zero());
  gyro_.assign(window_, Eigen::Vector3d::Zero());
}

void ZeroVelocityDetector::reset() {
  head_ = count_ = n_ = 0;
  min_q_.clear();
  max_q_.clear();
  in_stance_ = below_ = false;
  below_since_ns_ = 0;
  last_ = ZvDecision{};
}

double ZeroVelocityDetector::statistic() const {
  const double w = static_cast<double>(window_);
  Eigen::Vector3d sum_a = Eigen::Vector3d::Zero();
  double sum_a2 = 0.0, sum_w2 = 0.0, sum_norm = 0.0, sum_norm2 = 0.0;
  for (std::size_t i = 0; i < window_; ++i) {
    sum_a += acc_[i];
    const double a2 = acc_[i].squaredNorm();
    sum_a2 += a2;
    sum_w2 += gyro_[i].squaredNorm();
    const double an = std::sqrt(a2);
    sum_norm += an;
    sum_norm2 += a2;
  }
  const double ia2 = 1.0 / (sigma_a_ * sigma_a_), iw2 = 1.0 / (sigma_w_ * sigma_w_);
  // sum |a_k - g u|^2 with u = a_bar/|a_bar| is sum |a_k|^2 - 2 g |sum a_k| + W g^2 (u . sum a = |sum a|);
  // sum |a_k - a_bar|^2 is sum |a_k|^2 - |sum a_k|^2 / W. Both clamped at 0 against rounding.
  const double var_a = std::max(0.0, sum_a2 - sum_a.squaredNorm() / w);
  const double acc_term = acc3_ ? std::max(0.0, sum_a2 - 2.0 * gravity_ * sum_a.norm() + w * gravity_ * gravity_) : var_a;
  switch (kind_) {
    case DetectorKind::shoe:
    case DetectorKind::adaptive:
      return ((have_acc_ ? acc_term * ia2 : 0.0) + (have_gyro_ ? sum_w2 * iw2 : 0.0)) / w;
    case DetectorKind::ared: return sum_w2 * iw2 / w;
    case DetectorKind::amv: return var_a * ia2 / w;
    case DetectorKind::mag: {
      // sum (|a_k| - c)^2 with c = g (three axes) or the window mean of |a_k|.
      const double c = acc3_ ? gravity_ : sum_norm / w;
      return std::max(0.0, sum_norm2 - 2.0 * c * sum_norm + w * c * c) * ia2 / w;
    }
  }
  return 0.0;
}

double ZeroVelocityDetector::adaptive_threshold(double t) {
  // Sliding min and max of log10 T over the last horizon_ samples (monotone deques).
  const double z = std::log10(std::max(t, 1e-300));
  while (!min_q_.empty() && min_q_.back().second >= z) min_q_.pop_back();
  min_q_.emplace_back(n_, z);
  while (!max_q_.empty() && max_q_.back().second <= z) max_q_.pop_back();
  max_q_.emplace_back(n_, z);
  while (min_q_.front().first + horizon_ <= n_) min_q_.pop_front();
  while (max_q_.front().first + horizon_ <= n_) max_q_.pop_front();
  // Until a whole horizon has been seen the gait's floor is unknown (a first swing would look like a
  // stance against itself): the floor alone decides.
  if (n_ + 1 < horizon_) return floor_;
  const double lo = min_q_.front().second, hi = max_q_.front().second;
  const double thr = std::pow(10.0, lo + fraction_ * (hi - lo));
  return std::clamp(thr, floor_, ceiling_);
}

ZvDecision ZeroVelocityDetector::push(const ImuSample& s) {
  const AxisMask p = s.present & axes_;
  acc_[head_] = masked(s.f_ib_b, p, kAccX, kAccY, kAccZ);
  gyro_[head_] = masked(s.w_ib_b, p, kGyroX, kGyroY, kGyroZ);
  head_ = (head_ + 1) % window_;
  if (count_ < window_) ++count_;
  ZvDecision d;
  d.t_ns = s.t_ns;
  if (count_ < window_) {
    d.threshold = kind_ == DetectorKind::adaptive ? floor_ : threshold_;
    last_ = d;
    return d;
  }
  d.valid = true;
  d.statistic = statistic();
  d.threshold = kind_ == DetectorKind::adaptive ? adaptive_threshold(d.statistic) : threshold_;
  ++n_;
  const double limit = in_stance_ ? d.threshold * hysteresis_ : d.threshold;
  const bool below = d.statistic < limit;
  if (below && !below_) below_since_ns_ = s.t_ns;
  below_ = below;
  if (!below) {
    in_stance_ = false;
  } else if (!in_stance_) {
    in_stance_ = dt_seconds(below_since_ns_, s.t_ns) >= min_still_s_;
  }
  d.still = in_stance_;
  last_ = d;
  return d;
}

std::vector<ZvDecision> detect_zero_velocity(const std::vector<ImuSample>& samples, const DetectorConfig& config,
                                             const ImuNoise& noise, double gravity_mps2, double rate_hz,
                                             AxisMask axes) {
  ZeroVelocityDetector det(config, noise, gravity_mps2, rate_hz, axes);
  std::vector<ZvDecision> out;
  out.reserve(samples.size());
  for (const auto& s : samples) out.push_back(det.push(s));
  return out;
}

}  // namespace memsnav::nav
