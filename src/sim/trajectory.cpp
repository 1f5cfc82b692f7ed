#include "memsnav/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "memsnav/core/units.hpp"

namespace memsnav::sim {

namespace {

constexpr double kPi = units::kPi;
constexpr double kTrackLength_m = 2.27;              // Pasco track, report 6.4
constexpr double kSr50MaxRate_radps = units::deg_to_rad(4.0);  // SR50 stage, report 6.3

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

/// Cosine-ramped move of total displacement D over T with ramps r: value, rate, 2nd and 3rd derivative.
struct Profile {
  double s = 0.0, v = 0.0, a = 0.0, j = 0.0;
};

Profile ramp_profile(double tau, double T, double r, double D) {
  Profile out;
  if (T <= 0.0) {
    out.s = D;
    return out;
  }
  if (r <= 0.0) {  // constant speed (abrupt start/stop)
    const double vc = D / T;
    out.s = vc * tau;
    out.v = vc;
    return out;
  }
  const double vc = D / (T - r);
  const double w = kPi / r;
  if (tau < r) {
    out.s = 0.5 * vc * (tau - std::sin(w * tau) / w);
    out.v = 0.5 * vc * (1.0 - std::cos(w * tau));
    out.a = 0.5 * vc * w * std::sin(w * tau);
    out.j = 0.5 * vc * w * w * std::cos(w * tau);
  } else if (tau <= T - r) {
    out.s = 0.5 * vc * r + vc * (tau - r);
    out.v = vc;
  } else {
    const double u = T - tau;
    out.s = D - 0.5 * vc * (u - std::sin(w * u) / w);
    out.v = 0.5 * vc * (1.0 - std::cos(w * u));
    out.a = -0.5 * vc * w * std::sin(w * u);
    out.j = 0.5 * vc * w * w * std::cos(w * u);
  }
  return out;
}

struct BuiltSegment {
  Segment seg;
  double t0 = 0.0;         // start time, s
  double T = 0.0;          // duration, s
  double x0 = 0.0, y0 = 0.0;  // start position, m
  double psi0 = 0.0;       // start heading, rad
  double D = 0.0;          // move: distance (m); turn: angle (rad)
  double ux = 0.0, uy = 0.0;  // move: unit direction in n
};

class ScriptTrajectory final : public Trajectory {
 public:
  ScriptTrajectory(const std::vector<Segment>& segments, const PlanarParams& common, std::string name)
      : vib_(common.vibration), name_(std::move(name)) {
    if (!finite_nonneg(common.preroll_s) || !finite_nonneg(common.postroll_s) ||
        !std::isfinite(common.initial_heading_rad))
      throw std::invalid_argument("trajectory: pre-roll/post-roll must be finite and >= 0");
    if (!finite_nonneg(vib_.along_mps2) || !finite_nonneg(vib_.across_mps2) ||
        !(std::isfinite(vib_.frequency_hz) && vib_.frequency_hz > 0.0))
      throw std::invalid_argument("trajectory: vibration amplitudes must be >= 0 and frequency > 0");
    std::vector<Segment> all;
    if (common.preroll_s > 0.0) all.push_back(Segment::wait(common.preroll_s));
    all.insert(all.end(), segments.begin(), segments.end());
    if (common.postroll_s > 0.0) all.push_back(Segment::wait(common.postroll_s));
    double t = 0.0, x = 0.0, y = 0.0, psi = common.initial_heading_rad;
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Segment& s = all[i];
      BuiltSegment b;
      b.seg = s;
      b.t0 = t;
      b.x0 = x;
      b.y0 = y;
      b.psi0 = psi;
      const std::string where = "trajectory segment " + std::to_string(i) + ": ";
      switch (s.kind) {
        case Segment::Kind::wait:
          if (!finite_nonneg(s.duration_s)) throw std::invalid_argument(where + "wait duration must be >= 0");
          b.T = s.duration_s;
          break;
        case Segment::Kind::move: {
          if (!(std::isfinite(s.duration_s) && s.duration_s > 0.0))
            throw std::invalid_argument(where + "move duration must be > 0");
          if (!std::isfinite(s.dx_m) || !std::isfinite(s.dy_m)) throw std::invalid_argument(where + "move not finite");
          if (!finite_nonneg(s.ramp_s) || 2.0 * s.ramp_s > s.duration_s)
            throw std::invalid_argument(where + "ramp must be >= 0 and at most half the move duration");
          b.T = s.duration_s;
          b.D = std::hypot(s.dx_m, s.dy_m);
          if (b.D > 0.0) {
            b.ux = s.dx_m / b.D;
            b.uy = s.dy_m / b.D;
          }
          x += s.dx_m;
          y += s.dy_m;
          break;
        }
        case Segment::Kind::turn: {
          if (!std::isfinite(s.angle_rad)) throw std::invalid_argument(where + "turn angle not finite");
          if (!(std::isfinite(s.rate_radps) && s.rate_radps > 0.0))
            throw std::invalid_argument(where + "turn rate must be > 0");
          if (!finite_nonneg(s.ramp_s)) throw std::invalid_argument(where + "turn ramp must be >= 0");
          b.T = std::fabs(s.angle_rad) / s.rate_radps + s.ramp_s;
          if (s.duration_s > 0.0) {
            if (s.duration_s < 2.0 * s.ramp_s) throw std::invalid_argument(where + "turn duration < 2 ramps");
            b.T = s.duration_s;  // explicit duration wins (rate then only a bound)
          }
          b.D = s.angle_rad;
          psi += s.angle_rad;
          break;
        }
      }
      t += b.T;
      segs_.push_back(b);
      starts_.push_back(b.t0);
    }
    duration_ = t;
    final_.t_s = t;
    final_.p_nb_n = Eigen::Vector3d(x, y, 0.0);
    final_.heading_rad = psi;
    final_.still = true;
    final_.segment = segs_.empty() ? 0 : static_cast<int>(segs_.size()) - 1;
    initial_.heading_rad = common.initial_heading_rad;
    const double w = 2.0 * kPi * vib_.frequency_hz;
    amp_along_m_ = vib_.along_mps2 / (w * w);
    amp_across_m_ = vib_.across_mps2 / (w * w);
  }

  TruthState at(double t_s) const override {
    if (!(t_s > 0.0)) {
      TruthState s = initial_;
      s.t_s = t_s;
      return s;
    }
    if (t_s >= duration_) {
      TruthState s = final_;
      s.t_s = t_s;
      return s;
    }
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), t_s);
    const std::size_t k = static_cast<std::size_t>(it - starts_.begin()) - 1;
    const BuiltSegment& b = segs_[k];
    const double tau = t_s - b.t0;
    TruthState s;
    s.t_s = t_s;
    s.segment = static_cast<int>(k);
    s.p_nb_n = Eigen::Vector3d(b.x0, b.y0, 0.0);
    s.heading_rad = b.psi0;
    switch (b.seg.kind) {
      case Segment::Kind::wait:
        s.still = true;
        break;
      case Segment::Kind::move: {
        const Profile p = ramp_profile(tau, b.T, b.seg.ramp_s, b.D);
        s.p_nb_n.x() += p.s * b.ux;
        s.p_nb_n.y() += p.s * b.uy;
        s.v_nb_n = Eigen::Vector3d(p.v * b.ux, p.v * b.uy, 0.0);
        s.a_nb_n = Eigen::Vector3d(p.a * b.ux, p.a * b.uy, 0.0);
        s.still = false;
        if ((amp_along_m_ > 0.0 || amp_across_m_ > 0.0) && b.D > 0.0) {
          // Vibration with envelope e = speed / cruise speed (0 at rest, smooth).
          const double vc = b.seg.ramp_s > 0.0 ? b.D / (b.T - b.seg.ramp_s) : b.D / b.T;
          const double e = p.v / vc, e1 = p.a / vc, e2 = p.j / vc;
          const double w = 2.0 * kPi * vib_.frequency_hz;
          const double sn = std::sin(w * t_s), cs = std::cos(w * t_s);
          const double q = e * sn;
          const double q1 = e1 * sn + e * w * cs;
          const double q2 = e2 * sn + 2.0 * e1 * w * cs - e * w * w * sn;
          const double cx = -b.uy, cy = b.ux;  // across = 90 deg clockwise of the motion
          const double ax = amp_along_m_ * b.ux + amp_across_m_ * cx;
          const double ay = amp_along_m_ * b.uy + amp_across_m_ * cy;
          s.p_nb_n.x() += ax * q;
          s.p_nb_n.y() += ay * q;
          s.v_nb_n.x() += ax * q1;
          s.v_nb_n.y() += ay * q1;
          s.a_nb_n.x() += ax * q2;
          s.a_nb_n.y() += ay * q2;
        }
        break;
      }
      case Segment::Kind::turn: {
        const Profile p = ramp_profile(tau, b.T, b.seg.ramp_s, b.D);
        s.heading_rad += p.s;
        s.yaw_rate_radps = p.v;
        s.yaw_accel_radps2 = p.a;
        s.still = false;
        break;
      }
    }
    return s;
  }

  double duration_s() const override { return duration_; }
  std::string name() const override { return name_; }

 private:
  std::vector<BuiltSegment> segs_;
  std::vector<double> starts_;
  Vibration vib_;
  double amp_along_m_ = 0.0, amp_across_m_ = 0.0;
  double duration_ = 0.0;
  TruthState initial_, final_;
  std::string name_;
};

// ---------------------------------------------------------------------------------------------------
class WalkTrajectory final : public Trajectory {
 public:
  explicit WalkTrajectory(const WalkParams& p) : p_(p) {
    if (p.steps < 0 || !(p.stride_period_s > 0.0) || !(p.stance_fraction > 0.0 && p.stance_fraction < 1.0) ||
        !finite_nonneg(p.stride_m) || !finite_nonneg(p.lift_m) || !std::isfinite(p.pitch_amplitude_rad) ||
        !finite_nonneg(p.heel_strike_mps2) || !(p.heel_strike_hz > 0.0) || !(p.heel_strike_decay_s > 0.0) ||
        !finite_nonneg(p.preroll_s) || !finite_nonneg(p.postroll_s) || !std::isfinite(p.heading_rad))
      throw std::invalid_argument("walk trajectory: invalid parameters");
    swing_ = p.stride_period_s * (1.0 - p.stance_fraction);
    stance_ = p.stride_period_s * p.stance_fraction;
    duration_ = p.preroll_s + p.steps * p.stride_period_s + p.postroll_s;
    const double w = 2.0 * kPi * p.heel_strike_hz;
    hs_amp_m_ = 2.0 * p.heel_strike_mps2 / (w * w);
    ch_ = std::cos(p.heading_rad);
    sh_ = std::sin(p.heading_rad);
  }

  TruthState at(double t_s) const override {
    TruthState s;
    s.t_s = t_s;
    s.heading_rad = p_.heading_rad;
    s.still = true;
    const double tw = t_s - p_.preroll_s;
    double fwd = 0.0, vf = 0.0, af = 0.0, z = 0.0, vz = 0.0, az = 0.0;
    if (tw > 0.0) {
      const double period = p_.stride_period_s;
      int k = static_cast<int>(std::floor(tw / period));
      if (k >= p_.steps) {
        fwd = p_.steps * p_.stride_m;
        k = p_.steps;
        s.segment = k;
        // heel-strike ringing of the last stride may still be decaying: continue it.
        if (p_.steps > 0) heel(tw - (p_.steps - 1) * period - swing_, z, vz, az, s.still);
      } else {
        s.segment = k;
        const double tau = tw - k * period;
        fwd = k * p_.stride_m;
        if (tau < swing_) {
          s.still = false;
          const double u = tau / swing_;
          // Forward: minimum-jerk displacement of one stride.
          const double u2 = u * u, u3 = u2 * u;
          fwd += p_.stride_m * (10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2);
          vf = p_.stride_m / swing_ * (30.0 * u2 - 60.0 * u3 + 30.0 * u3 * u);
          af = p_.stride_m / (swing_ * swing_) * (60.0 * u - 180.0 * u2 + 120.0 * u3);
          // Vertical lift: -h * 64 u^3 (1-u)^3 (z down), zero velocity and acceleration at both ends.
          const double om = 1.0 - u;
          const double g0 = u3 * om * om * om;
          const double g1 = 3.0 * u2 * om * om * (1.0 - 2.0 * u);
          const double g2 = 6.0 * u * om * ((1.0 - 2.0 * u) * (1.0 - 2.0 * u) - u * om);
          z = -64.0 * p_.lift_m * g0;
          vz = -64.0 * p_.lift_m * g1 / swing_;
          az = -64.0 * p_.lift_m * g2 / (swing_ * swing_);
          // Pitch: toe down after toe-off, toe up before heel strike; zero rate at both ends.
          const double sp = std::sin(kPi * u), cp = std::cos(kPi * u);
          constexpr double kNorm = 0.649519052838329;  // max of 2 sin^3 cos
          s.pitch_rad = -p_.pitch_amplitude_rad * 2.0 * sp * sp * sp * cp / kNorm;
          s.pitch_rate_radps =
              -p_.pitch_amplitude_rad * 2.0 * kPi * (3.0 * sp * sp * cp * cp - sp * sp * sp * sp) / kNorm / swing_;
        } else {
          heel(tau - swing_, z, vz, az, s.still);
        }
        // Ringing of the previous stride's heel strike is over by the next swing (stance >> decay).
      }
    }
    s.p_nb_n = Eigen::Vector3d(fwd * ch_, fwd * sh_, z);
    s.v_nb_n = Eigen::Vector3d(vf * ch_, vf * sh_, vz);
    s.a_nb_n = Eigen::Vector3d(af * ch_, af * sh_, az);
    return s;
  }

  double duration_s() const override { return duration_; }
  std::string name() const override { return "walk"; }

 private:
  // Heel-strike transient at stance time tau (s): z = -B e^{-tau/td} sin^2(w tau / 2) (upward first).
  void heel(double tau, double& z, double& vz, double& az, bool& still) const {
    const double td = p_.heel_strike_decay_s;
    const double w = 2.0 * kPi * p_.heel_strike_hz;
    if (tau < 0.0 || tau > 40.0 * td) {  // e^-40: nothing left
      z = vz = az = 0.0;
      still = true;
      return;
    }
    const double e = std::exp(-tau / td);
    const double sh = std::sin(0.5 * w * tau);
    const double s2 = sh * sh, sw = std::sin(w * tau), cw = std::cos(w * tau);
    const double B = -hs_amp_m_;
    z = B * e * s2;
    vz = B * e * (0.5 * w * sw - s2 / td);
    az = B * e * (0.5 * w * w * cw - w / td * sw + s2 / (td * td));
    still = tau > 5.0 * td;  // ringing below 1 % of its peak: the foot is at rest (zero-velocity)
  }

  WalkParams p_;
  double swing_ = 0.0, stance_ = 0.0, duration_ = 0.0, hs_amp_m_ = 0.0, ch_ = 1.0, sh_ = 0.0;
};

void check_common(const PlanarParams& c) {
  if (!finite_nonneg(c.preroll_s) || !finite_nonneg(c.postroll_s))
    throw std::invalid_argument("trajectory: pre-roll/post-roll must be >= 0");
}

}  // namespace

Segment Segment::wait(double duration_s) {
  Segment s;
  s.kind = Kind::wait;
  s.duration_s = duration_s;
  return s;
}
Segment Segment::move(double dx_m, double dy_m, double duration_s, double ramp_s) {
  Segment s;
  s.kind = Kind::move;
  s.dx_m = dx_m;
  s.dy_m = dy_m;
  s.duration_s = duration_s;
  s.ramp_s = ramp_s;
  return s;
}
Segment Segment::turn(double angle_rad, double rate_radps, double ramp_s) {
  Segment s;
  s.kind = Kind::turn;
  s.angle_rad = angle_rad;
  s.rate_radps = rate_radps;
  s.ramp_s = ramp_s;
  return s;
}

std::unique_ptr<Trajectory> make_script(const std::vector<Segment>& segments, const PlanarParams& common,
                                        std::string name) {
  return std::make_unique<ScriptTrajectory>(segments, common, std::move(name));
}

std::unique_ptr<Trajectory> make_stationary(double duration_s, double heading_rad) {
  if (!finite_nonneg(duration_s)) throw std::invalid_argument("stationary: duration must be >= 0");
  PlanarParams c;
  c.preroll_s = duration_s;
  c.postroll_s = 0.0;
  c.initial_heading_rad = heading_rad;
  return make_script({}, c, "stationary");
}

std::unique_ptr<Trajectory> make_rotary(const RotaryParams& p) {
  check_common(p.common);
  if (!(std::fabs(p.rate_radps) <= kSr50MaxRate_radps * (1.0 + 1e-12)) || p.rate_radps == 0.0)
    throw std::invalid_argument("rotary: rate must be non-zero and at most 4 deg/s (SR50 stage)");
  const double rate = std::fabs(p.rate_radps);
  std::vector<Segment> segs{Segment::turn(p.angle_rad, rate, p.ramp_s)};
  if (p.return_to_start) {
    segs.push_back(Segment::wait(p.hold_s));
    segs.push_back(Segment::turn(-p.angle_rad, rate, p.ramp_s));
  } else if (p.hold_s > 0.0) {
    segs.push_back(Segment::wait(p.hold_s));
  }
  PlanarParams c = p.common;
  c.vibration = Vibration::none();
  return make_script(segs, c, p.return_to_start ? "rotary-back" : "rotary");
}

std::unique_ptr<Trajectory> make_cart(const CartParams& p) {
  if (!(std::fabs(p.distance_m) <= kTrackLength_m))
    throw std::invalid_argument("cart: distance exceeds the 227 cm track");
  double dx = 0.0, dy = 0.0;
  const char* nm = "cart-x";
  switch (p.axis) {
    case CartAxis::plus_x: dx = p.distance_m; nm = "cart-x"; break;
    case CartAxis::minus_x: dx = -p.distance_m; nm = "cart-minus-x"; break;
    case CartAxis::plus_y: dy = p.distance_m; nm = "cart-y"; break;
    case CartAxis::minus_y: dy = -p.distance_m; nm = "cart-minus-y"; break;
  }
  // The unit's axes are the cart's: rotate the body displacement into n by the initial heading.
  const double c = std::cos(p.common.initial_heading_rad), s = std::sin(p.common.initial_heading_rad);
  return make_script({Segment::move(c * dx - s * dy, s * dx + c * dy, p.duration_s, p.ramp_s)}, p.common, nm);
}

std::unique_ptr<Trajectory> make_cart_xy(const CartXYParams& p) {
  if (!(std::hypot(p.dx_m, p.dy_m) <= kTrackLength_m * 2.0))
    throw std::invalid_argument("cart-xy: displacement not finite or beyond the room");
  return make_script({Segment::move(p.dx_m, p.dy_m, p.duration_s, p.ramp_s)}, p.common, "cart-xy");
}

std::unique_ptr<Trajectory> make_square(const SquareParams& p) {
  if (!(p.side_m > 0.0) || !std::isfinite(p.side_m)) throw std::invalid_argument("square: side must be > 0");
  // Figure 40 order: -Y, +X, +Y, -X (in the unit's initial frame).
  const double L = p.side_m;
  std::vector<Segment> segs;
  if (p.turn_at_corners) {
    // Always forward, turning +90 deg (clockwise) at each corner: forward, right, back, left in n.
    for (int i = 0; i < 4; ++i) {
      const double psi = p.common.initial_heading_rad + i * 0.5 * kPi;
      segs.push_back(Segment::move(L * std::cos(psi), L * std::sin(psi), p.leg_duration_s, p.ramp_s));
      segs.push_back(Segment::wait(p.corner_stop_s));
      segs.push_back(Segment::turn(0.5 * kPi, p.turn_rate_radps, 0.5));
      if (i < 3) segs.push_back(Segment::wait(p.corner_stop_s));
    }
  } else {
    const double c = std::cos(p.common.initial_heading_rad), s = std::sin(p.common.initial_heading_rad);
    const double legs[4][2] = {{0.0, -L}, {L, 0.0}, {0.0, L}, {-L, 0.0}};
    for (int i = 0; i < 4; ++i) {
      const double bx = legs[i][0], by = legs[i][1];
      segs.push_back(Segment::move(c * bx - s * by, s * bx + c * by, p.leg_duration_s, p.ramp_s));
      if (i < 3) segs.push_back(Segment::wait(p.corner_stop_s));
    }
  }
  return make_script(segs, p.common, "square");
}

std::unique_ptr<Trajectory> make_walk(const WalkParams& p) { return std::make_unique<WalkTrajectory>(p); }

std::vector<std::string> scenario_names() {
  return {"stationary", "rotary", "rotary-minus", "rotary-back", "cart-x", "cart-minus-x", "cart-y",
          "cart-minus-y", "cart-xy", "square", "square-turning", "walk"};
}

std::unique_ptr<Trajectory> make_named(const std::string& name, double preroll_s, double duration_s) {
  auto pre = [&](PlanarParams& c) {
    if (preroll_s >= 0.0) c.preroll_s = preroll_s;
  };
  if (name == "stationary") return make_stationary(duration_s);
  if (name == "rotary" || name == "rotary-minus" || name == "rotary-back") {
    RotaryParams p;
    if (name == "rotary-minus") p.angle_rad = -p.angle_rad;
    p.return_to_start = name == "rotary-back";
    pre(p.common);
    return make_rotary(p);
  }
  if (name.rfind("cart-", 0) == 0 && name != "cart-xy") {
    CartParams p;
    if (name == "cart-x") p.axis = CartAxis::plus_x;
    else if (name == "cart-minus-x") p.axis = CartAxis::minus_x;
    else if (name == "cart-y") p.axis = CartAxis::plus_y;
    else if (name == "cart-minus-y") p.axis = CartAxis::minus_y;
    else throw std::invalid_argument("unknown scenario '" + name + "'");
    pre(p.common);
    return make_cart(p);
  }
  if (name == "cart-xy") {
    CartXYParams p;  // report 6.5: +0.91 m X and -0.91 m Y simultaneously
    p.dx_m = 0.91;
    p.dy_m = -0.91;
    pre(p.common);
    return make_cart_xy(p);
  }
  if (name == "square" || name == "square-turning") {
    SquareParams p;
    p.turn_at_corners = name == "square-turning";
    pre(p.common);
    return make_square(p);
  }
  if (name == "walk") {
    WalkParams p;
    if (preroll_s >= 0.0) p.preroll_s = preroll_s;
    return make_walk(p);
  }
  throw std::invalid_argument("unknown scenario '" + name + "'");
}

}  // namespace memsnav::sim
