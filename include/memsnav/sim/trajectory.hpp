#pragma once
// Truth trajectories of the 2007 test bed (report 6.2-6.6, Figure 39): closed-form functions of time so
// that position, velocity and acceleration are exactly consistent and cheap to evaluate (one call per
// simulated frame). Frames per the conventions: n = local level, x along the unit's initial forward
// direction, y 90 deg clockwise from it, z down; body b = FRD. Heading (yaw) and the yaw rate are
// positive CLOCKWISE seen from above. All values SI (m, s, rad).
//
// Planar scenarios (stationary, rotary stage, cart, square, scripted) are built from one segment script
// (wait / move / turn); the foot-mounted walk is its own 3-D trajectory. Every scenario starts with a
// still pre-roll (default 20 s > 2 x 50 samples x 0.165 s) so the report's calibration (5.2.1) can run.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace memsnav::sim {

/// Truth at one instant. Vectors are in the navigation frame n (x fwd-initial, y right-initial, z down).
struct TruthState {
  double t_s = 0.0;                          ///< time since the start of the trajectory, s
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();  ///< position of the unit, m (z down; 0 for planar)
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();  ///< velocity, m/s
  Eigen::Vector3d a_nb_n = Eigen::Vector3d::Zero();  ///< kinematic acceleration (not specific force), m/s^2
  double heading_rad = 0.0;                  ///< yaw, rad, clockwise positive from n-x
  double yaw_rate_radps = 0.0;               ///< d(heading)/dt, rad/s, clockwise positive
  double yaw_accel_radps2 = 0.0;             ///< d^2(heading)/dt^2, rad/s^2
  double roll_rad = 0.0;                     ///< roll of the trajectory itself (foot walk), rad
  double pitch_rad = 0.0;                    ///< pitch, rad (nose up positive)
  double roll_rate_radps = 0.0;              ///< d(roll)/dt, rad/s
  double pitch_rate_radps = 0.0;             ///< d(pitch)/dt, rad/s
  bool still = true;                         ///< true while the unit is at rest (zero velocity, e.g. stance)
  int segment = 0;                           ///< index of the active segment (scripts), step (walk)
};

/// A deterministic truth trajectory. Implementations are immutable, so one object may be shared by
/// several simulators and threads.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Truth at time t_s (s). Before 0 it is the initial state; after duration_s() the final state
  /// (at rest). Never throws for finite t_s.
  virtual TruthState at(double t_s) const = 0;
  /// Length of the scenario, s (pre-roll included).
  virtual double duration_s() const = 0;
  /// Short scenario name ("stationary", "rotary", "cart-x", "square", "script", "walk").
  virtual std::string name() const = 0;
};

// ---------------------------------------------------------------------------------------------------
// Segment scripts (planar). A move translates without rotating; a turn rotates in place; a wait holds.

/// One scripted segment. Moves and turns use a cosine-ramped velocity profile: the speed rises as
/// (1 - cos(pi t / ramp_s)) / 2 over ramp_s, cruises, and falls the same way (jerk finite, acceleration
/// continuous), the cart/stage behaviour "realistic start/stop acceleration".
struct Segment {
  enum class Kind { wait, move, turn };
  Kind kind = Kind::wait;
  double duration_s = 0.0;  ///< wait/move: segment length, s. turn: 0 = derived from angle/rate
  double dx_m = 0.0;        ///< move: displacement along n-x, m
  double dy_m = 0.0;        ///< move: displacement along n-y, m
  double angle_rad = 0.0;   ///< turn: heading change, rad (clockwise positive)
  double rate_radps = 0.0;  ///< turn: cruise rate magnitude, rad/s (> 0)
  double ramp_s = 0.5;      ///< move/turn: duration of the acceleration (and deceleration) ramp, s

  static Segment wait(double duration_s);
  static Segment move(double dx_m, double dy_m, double duration_s, double ramp_s = 1.0);
  static Segment turn(double angle_rad, double rate_radps, double ramp_s = 0.5);
};

/// Cart vibration while moving (the cart rolling on its track): sinusoid along and across the motion,
/// its amplitude following the normalised speed so it vanishes at rest. Accelerations in m/s^2 (peak).
struct Vibration {
  double along_mps2 = 0.0;   ///< peak acceleration along the motion, m/s^2
  double across_mps2 = 0.0;  ///< peak acceleration across the motion, m/s^2
  double frequency_hz = 3.0; ///< vibration frequency, Hz
  static Vibration none() { return {}; }
  /// Assumed default for the report's cart (no figure in the report): 0.05 / 0.03 m/s^2 at 3 Hz.
  static Vibration cart_default() { return {0.05, 0.03, 3.0}; }
};

/// Parameters common to the planar scenarios.
struct PlanarParams {
  double preroll_s = 20.0;       ///< still time before the first motion, s (calibration needs >= 16.5 s)
  double postroll_s = 10.0;      ///< still time after the last motion, s
  double initial_heading_rad = 0.0;  ///< heading at t = 0, rad (0: unit forward = n-x)
  Vibration vibration{};         ///< applied to moves only
};

/// A planar trajectory from a list of segments, with the pre-roll/post-roll waits of `common` added.
/// Throws std::invalid_argument for bad segments (negative durations, ramp longer than half a move, a
/// turn with zero rate, NaN).
std::unique_ptr<Trajectory> make_script(const std::vector<Segment>& segments, const PlanarParams& common = {},
                                        std::string name = "script");

/// Stationary unit for duration_s (s); the pre-roll is part of it.
std::unique_ptr<Trajectory> make_stationary(double duration_s, double heading_rad = 0.0);

/// SR50 rotary stage (report 6.3): after the pre-roll, rotate by angle_rad at rate_radps (|rate| up to
/// 4 deg/s = 0.0698 rad/s on the SR50; throws beyond), hold for hold_s, then optionally rotate back.
struct RotaryParams {
  double angle_rad = 1.5707963267948966;   ///< +90 deg (clockwise)
  double rate_radps = 0.03490658503988659; ///< 2 deg/s
  double ramp_s = 0.5;                     ///< stage acceleration ramp, s
  double hold_s = 10.0;                    ///< still time between the rotation and the return, s
  bool return_to_start = false;            ///< rotate back by -angle_rad after hold_s
  PlanarParams common{};
};
std::unique_ptr<Trajectory> make_rotary(const RotaryParams& p);

/// 1-D cart on the 227 cm track (report 6.4): move distance_m along the unit's +X (forward), -X, +Y
/// (right) or -Y in duration_s. Throws when |distance| exceeds the track length 2.27 m.
enum class CartAxis { plus_x, minus_x, plus_y, minus_y };
struct CartParams {
  CartAxis axis = CartAxis::plus_x;
  double distance_m = 1.0;   ///< m, about 1 m in the report
  double duration_s = 10.0;  ///< s, about 10 s in the report
  double ramp_s = 1.5;       ///< start and stop acceleration ramps, s
  PlanarParams common{.preroll_s = 20.0, .postroll_s = 10.0, .initial_heading_rad = 0.0,
                      .vibration = Vibration::cart_default()};
};
std::unique_ptr<Trajectory> make_cart(const CartParams& p);

/// Simultaneous X and Y motion (report 6.5): one move of (dx_m, dy_m) in duration_s.
struct CartXYParams {
  double dx_m = 0.7;
  double dy_m = 0.7;
  double duration_s = 10.0;
  double ramp_s = 1.5;
  PlanarParams common{.preroll_s = 20.0, .postroll_s = 10.0, .initial_heading_rad = 0.0,
                      .vibration = Vibration::cart_default()};
};
std::unique_ptr<Trajectory> make_cart_xy(const CartXYParams& p);

/// Square of side_m (0.91 m, Figure 39) walked clockwise (forward, right, back, left) with stops of
/// corner_stop_s at each corner; the unit keeps its heading (the cart is pushed, not turned) unless
/// turn_at_corners, in which case it turns +90 deg at each corner and always moves forward.
struct SquareParams {
  double side_m = 0.91;
  double leg_duration_s = 9.0;
  double ramp_s = 1.5;
  double corner_stop_s = 5.0;
  bool turn_at_corners = false;
  double turn_rate_radps = 0.3490658503988659;  ///< 20 deg/s when turning at corners
  PlanarParams common{.preroll_s = 20.0, .postroll_s = 10.0, .initial_heading_rad = 0.0,
                      .vibration = Vibration::cart_default()};
};
std::unique_ptr<Trajectory> make_square(const SquareParams& p);

// ---------------------------------------------------------------------------------------------------
// Foot-mounted walk (for the zero-velocity work): a sensor on the foot, walking straight along the
// initial heading. Each step (of one foot) = stance (foot still on the ground; `still` = true after the
// heel-strike transient) + swing (foot lifts, moves forward stride_m, pitches toe-down/up, lands).
struct WalkParams {
  int steps = 10;                 ///< number of strides of the instrumented foot
  double stride_m = 1.4;          ///< forward displacement per stride, m
  double stride_period_s = 1.1;   ///< stance + swing, s
  double stance_fraction = 0.6;   ///< fraction of the period the foot is on the ground
  double lift_m = 0.12;           ///< peak foot clearance, m
  double pitch_amplitude_rad = 0.5;  ///< peak foot pitch during swing, rad
  double heel_strike_mps2 = 20.0; ///< peak vertical acceleration of the heel-strike transient, m/s^2
  double heel_strike_hz = 25.0;   ///< its ring frequency, Hz
  double heel_strike_decay_s = 0.02;  ///< its decay time constant, s
  double preroll_s = 20.0;        ///< standing still before the first step, s
  double postroll_s = 5.0;
  double heading_rad = 0.0;       ///< walking direction, rad clockwise from n-x
};
std::unique_ptr<Trajectory> make_walk(const WalkParams& p);

/// Names accepted by make_named(): "stationary", "rotary" (+90 deg at 2 deg/s), "rotary-minus"
/// (-90 deg), "rotary-back" (+90 then back), "cart-x", "cart-minus-x", "cart-y", "cart-minus-y" (1 m in
/// 10 s), "cart-xy" (+0.91 m X, -0.91 m Y), "square" (0.91 m, heading kept), "square-turning", "walk".
std::vector<std::string> scenario_names();

/// A built-in scenario by name with its default parameters (report values); preroll_s < 0 keeps the
/// scenario's default pre-roll. duration_s applies to "stationary" only (s). Throws
/// std::invalid_argument for an unknown name.
std::unique_ptr<Trajectory> make_named(const std::string& name, double preroll_s = -1.0,
                                       double duration_s = 120.0);

}  // namespace memsnav::sim
