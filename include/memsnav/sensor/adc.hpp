#pragma once
// The ADC front end as the report uses it (5.2.2-5.2.3): an N-bit converter with reference vref,
// counts -> volts = counts * vref / (2^N - 1) (10 bits, 5 V: x 5/1023 = 0.0048876 V/count).
// Pure functions; a defective count is reported in the return value so the reader can name file/line.
#include <cstdint>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::sensor {

/// Throws std::invalid_argument unless 1 <= bits <= 30 and vref_V > 0 (finite).
void validate(const AdcConfig& adc);

/// counts -> volts, V: counts * vref_V / (2^bits - 1). No range check (see check_counts).
double counts_to_volts(const AdcConfig& adc, double counts);

/// What the simulator's converter produces for an input voltage: nearest code, clipped to 0..2^N-1.
struct Quantized {
  std::int64_t counts = 0;
  bool clipped = false;  ///< input was below 0 V or above vref (code pinned at 0 / full scale)
};
/// volts (V) -> counts, rounding to nearest and clipping. NaN input throws std::invalid_argument.
Quantized volts_to_counts(const AdcConfig& adc, double volts);

enum class CountStatus { ok, not_finite, not_integer, negative, above_full_scale };
/// Human-readable reason for a non-ok status ("count 1024 above full scale 1023").
const char* describe(CountStatus s);

/// A checked raw sample.
struct CheckedSample {
  CountStatus status = CountStatus::ok;  ///< not ok -> the sample must be rejected
  double volts = 0.0;                    ///< V (valid when status == ok)
  bool at_adc_limit = false;             ///< count is 0 or full scale: the true voltage may lie beyond
  bool beyond_swing = false;             ///< voltage at/beyond the sensor's output swing
  bool saturated() const { return at_adc_limit || beyond_swing; }
};
/// Check one raw count: rejects NaN/inf, non-integers and counts outside 0..2^N-1; converts; flags
/// saturation at the ADC limits and, when `sensor` is given, at the sensor's output swing at supply_V
/// (NaN = the profile's nominal supply).
CheckedSample check_counts(const AdcConfig& adc, double counts, const AnalogSensorProfile* sensor = nullptr,
                           double supply_V = kNaN);

}  // namespace memsnav::sensor
