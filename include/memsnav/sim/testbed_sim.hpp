#pragma once
// The digital twin of the 2007 test bed: an ADXL203 (x, y) and an ADXRS150 (yaw) behind their RC
// output filters, read by a 10-bit ADC every ~0.165 s. Produces Frames of raw counts, exactly what the
// recorder produced, plus the truth of each frame. No I/O; seeded and reproducible: the same
// (config, trajectory, switches, params, timing, seed, unit index) gives bit-identical frames.
//
// Channels (in this order): acc_x_counts, acc_y_counts, gyro_z_counts, then gyro_temp_counts when the
// gyro profile has a TEMP pin, then supply_V when supply ripple is on.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/sensor/profile.hpp"
#include "memsnav/sim/error_model.hpp"
#include "memsnav/sim/rng.hpp"
#include "memsnav/sim/trajectory.hpp"

namespace memsnav::sim {

/// Everything that configures one simulated recording besides the trajectory.
struct SimConfig {
  ErrorSwitches switches = ErrorSwitches::report_2007();
  ErrorParams params{};
  TimingModel timing{};
  std::uint64_t seed = 1;
  std::uint64_t unit_index = 0;  ///< which physical unit (per-unit draw stream); runs of one unit share it
  std::int64_t max_frames = -1;  ///< stop after this many frames; < 0: no frame limit
  /// Record until this time, s, even beyond the trajectory's end (the unit then rests in its final
  /// state); < 0: until the end of the trajectory.
  double duration_s = -1.0;
};

/// Random-stream numbers (derive_seed(seed, kStream... + 64 * unit_index)); public so that tests can
/// check stream independence.
enum class Stream : std::uint64_t {
  unit = 0, timing = 1, noise_acc_x = 2, noise_acc_y = 3, noise_gyro = 4, bias_acc_x = 5, bias_acc_y = 6,
  bias_gyro = 7, walk_acc_x = 8, walk_acc_y = 9, walk_gyro = 10, spikes = 11, supply = 12, temp_pin = 13,
};

class TestBedSimulator final : public Source {
 public:
  /// The trajectory is shared (immutable). Throws std::invalid_argument for an inconsistent config
  /// (missing capacitor/ADC figures, non-positive interval, filter_substeps < 1).
  TestBedSimulator(const sensor::TestBedConfig& cfg, std::shared_ptr<const Trajectory> trajectory,
                   const SimConfig& sim, RecordingInfo info = {});
  ~TestBedSimulator() override;
  TestBedSimulator(const TestBedSimulator&) = delete;
  TestBedSimulator& operator=(const TestBedSimulator&) = delete;

  const Layout& layout() const override;
  const RecordingInfo& info() const override;
  /// Next frame (t_ns from 0 at the first sample); false once past the trajectory (or max_frames).
  bool next(Frame& out) override;

  /// Truth of the last frame delivered by next()/generate().
  const TruthState& truth() const;
  /// Die temperature (K) and supply (V) at the last frame.
  double temperature_K() const;
  double supply_V() const;

  /// Bulk path: up to n frames into out[0..n); returns the number written (fewer at the end). With
  /// truth != nullptr the truth of each frame is written too. Same stream of frames as next().
  std::size_t generate(std::size_t n, Frame* out, TruthState* truth = nullptr);
  /// Bulk path with a callback per frame (frame, truth); stops early when it returns false.
  std::size_t generate(std::size_t n, const std::function<bool(const Frame&, const TruthState&)>& cb);

  /// The per-unit draw in use.
  const UnitDraw& unit() const;
  /// Noise sigma at the sampled output (V) of channel 0 = acc_x, 1 = acc_y, 2 = gyro, as modelled.
  double white_sigma_V(int channel) const;
  /// RC bandwidths, Hz.
  double accel_bandwidth_hz() const;
  double gyro_bandwidth_hz() const;
  /// Number of channels that are analog sensor outputs converted by the ADC (3 or 4).
  std::size_t adc_channels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The ideal counts of a voltage: v / vref * (2^N - 1), rounded when quantise, clipped to
/// [0, 2^N - 1] when clip (flag `clipped` set). Exposed for tests and the legacy writer.
double volts_to_counts(double v, const sensor::AdcConfig& adc, bool quantise, bool clip, bool* clipped = nullptr);

/// Frames a scenario of duration_s (s) yields at mean interval mean_s (s): for sizing buffers.
std::size_t expected_frames(double duration_s, double mean_s);

}  // namespace memsnav::sim
