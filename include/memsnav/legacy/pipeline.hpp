#pragma once
// The 2007 report's five-step positioning pipeline (sections 5.2.1-5.2.5), exactly as written, as a pure
// streaming core (no I/O). Per sample i (counts c_i, time t_i):
//   v   = c * vref / (2^bits - 1)                        [V]      (report: c * 5/1023)
//   a   = (v - bias) / sf_V_per_g * 9.80665              [m/s^2]  (zeroed when |a| < threshold)
//   r   = (v - bias) / sf_V_per_dps                      [deg/s]  (positive clockwise, as the ADXRS150)
// N samples give N-1 intervals; interval i uses dt = t[i+1] - t[i] and the values of sample i:
//   dx  = vx*dt + a_x*dt^2/2 ;  vx += a_x*dt              (same for y)         [m], [m/s]
//   G  += r*dt                                           [deg]    (G is updated BEFORE Phi of interval i)
//   th  = atan2(dy, dx) ; Phi = th + G ; P = sqrt(dx^2 + dy^2)
//   X  += P*cos(Phi) ;  Y += P*sin(Phi)                  [m]      (n frame: x initial forward, y initial right)
// See docs/pipeline.md for a worked example.
#include <cstddef>
#include <cstdint>
#include <span>

namespace memsnav::legacy {

/// Conversion constants. Defaults are the report's: 10-bit ADC at 5 V, ADXL203 1.000 V/g,
/// ADXRS150 12.5 mV/(deg/s), no threshold.
struct Params {
  int adc_bits = 10;                  ///< ADC resolution, bits (counts 0 .. 2^bits - 1)
  double vref_V = 5.0;                ///< ADC full scale, V
  double acc_x_sf_V_per_g = 1.0;      ///< accelerometer X sensitivity, V/g
  double acc_y_sf_V_per_g = 1.0;      ///< accelerometer Y sensitivity, V/g
  double gyro_sf_V_per_dps = 0.0125;  ///< gyro sensitivity, V/(deg/s)
  double threshold_mps2 = 0.0;        ///< |a| below this is replaced by 0, m/s^2 (report 5.2.4 used 0.15); 0 = off

  /// 2^bits - 1.
  std::int64_t max_count() const { return (std::int64_t{1} << adc_bits) - 1; }
  /// vref / (2^bits - 1), V per count.
  double volts_per_count() const { return vref_V / static_cast<double>(max_count()); }
  /// Throws std::invalid_argument unless 1 <= bits <= 31, vref > 0 and sensitivities are finite and non-zero
  /// and threshold >= 0.
  void validate() const;
};

/// Zero-input output of each channel (report step 1, cal.txt), V.
struct Bias {
  double acc_x_V = 0.0;
  double acc_y_V = 0.0;
  double gyro_V = 0.0;
};

/// Final state after all samples.
struct Result {
  double x_m = 0.0;          ///< X, n frame (initial forward), m
  double y_m = 0.0;          ///< Y, n frame (initial right), m
  double heading_deg = 0.0;  ///< G after the last interval, deg, clockwise positive
  std::size_t samples = 0;   ///< samples pushed (intervals = samples - 1)
};

/// Bias-removed values of one sample (report step 3, accelxcal/accelycal/gyrocal.txt) and its SI values.
struct SampleValues {
  double acc_x_cal_V = 0.0;  ///< v - bias, V
  double acc_y_cal_V = 0.0;  ///< V
  double gyro_cal_V = 0.0;   ///< V
  double acc_x_mps2 = 0.0;   ///< after threshold, m/s^2
  double acc_y_mps2 = 0.0;   ///< m/s^2
  double rate_dps = 0.0;     ///< deg/s, clockwise positive
};

/// Everything computed for one interval (steps 4 and 5), for the intermediate-file writers.
struct IntervalValues {
  double dt_s = 0.0;     ///< t[i+1] - t[i], s
  double dx_m = 0.0;     ///< positionx.txt: displacement along body x during the interval, m
  double dy_m = 0.0;     ///< positiony.txt: m
  double vx_mps = 0.0;   ///< body-axis velocity after the interval, m/s
  double vy_mps = 0.0;   ///< m/s
  double G_deg = 0.0;    ///< positiong.txt: accumulated rotation after the interval, deg
  double theta_rad = 0.0;///< atan2(dy, dx), rad
  double phi_rad = 0.0;  ///< theta + G, rad
  double P_m = 0.0;      ///< sqrt(dx^2 + dy^2), m
  double X_m = 0.0;      ///< xposition.txt: X after the interval, m
  double Y_m = 0.0;      ///< yposition.txt: Y after the interval, m
};

/// Streaming integrator: constant memory, one sample at a time. Times must strictly increase (checked:
/// std::invalid_argument otherwise; the file readers report bad times with file and line before this).
class Integrator {
 public:
  Integrator(const Params& params, const Bias& bias);

  /// Push sample i: time t_ns (ns), raw counts of the three channels (not range-checked here; the
  /// readers check 0 .. 2^bits - 1). Returns true when this push completed an interval (every push but
  /// the first); last_interval() then describes interval i-1.
  bool push(std::int64_t t_ns, double acc_x_counts, double acc_y_counts, double gyro_counts);

  /// Values of the sample pushed last (valid after the first push).
  const SampleValues& last_sample() const { return cur_; }
  /// Interval completed by the last push (valid when push returned true).
  const IntervalValues& last_interval() const { return iv_; }
  /// State after all samples pushed so far.
  Result result() const { return Result{iv_.X_m, iv_.Y_m, iv_.G_deg, n_}; }
  std::size_t samples() const { return n_; }
  const Params& params() const { return p_; }
  const Bias& bias() const { return b_; }

  /// Step 3 for one sample: counts -> bias-removed volts and SI values (pure, no state).
  SampleValues convert(double acc_x_counts, double acc_y_counts, double gyro_counts) const;

 private:
  Params p_;
  Bias b_;
  double v_per_count_;
  std::size_t n_ = 0;
  std::int64_t t_prev_ns_ = 0;
  SampleValues cur_{};
  SampleValues prev_{};
  IntervalValues iv_{};
};

/// Whole-record convenience: all spans the same length (std::invalid_argument otherwise), counts per
/// sample, t_ns strictly increasing (ns).
Result process(const Params& params, const Bias& bias, std::span<const std::int64_t> t_ns,
               std::span<const double> acc_x_counts, std::span<const double> acc_y_counts,
               std::span<const double> gyro_counts);

/// Streaming mean of the first samples' volts (report step 1 averaged 50 samples per sensor).
class BiasAccumulator {
 public:
  explicit BiasAccumulator(const Params& params);
  void push(double acc_x_counts, double acc_y_counts, double gyro_counts);
  std::size_t count() const { return n_; }
  /// Mean volts per channel; std::invalid_argument when nothing was pushed.
  Bias bias() const;

 private:
  double v_per_count_;
  std::size_t n_ = 0;
  double sx_ = 0.0, sy_ = 0.0, sg_ = 0.0;  // sums of counts
};

/// --calibrate-first N: bias = mean volts of the first n samples of each channel (counts). Throws
/// std::invalid_argument when n == 0 or a span is shorter than n.
Bias bias_from_first(std::size_t n, const Params& params, std::span<const double> acc_x_counts,
                     std::span<const double> acc_y_counts, std::span<const double> gyro_counts);

}  // namespace memsnav::legacy
