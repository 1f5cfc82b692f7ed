#include "memsnav/sensor/adc.hpp"

#include <cmath>
#include <stdexcept>

#include "memsnav/sensor/analog.hpp"

namespace memsnav::sensor {

void validate(const AdcConfig& adc) {
  if (adc.bits < 1 || adc.bits > 30) throw std::invalid_argument("ADC bits must be 1..30");
  if (!std::isfinite(adc.vref_V) || !(adc.vref_V > 0.0)) throw std::invalid_argument("ADC vref must be > 0 V");
}

double counts_to_volts(const AdcConfig& adc, double counts) {
  // Multiply by vref first, then divide: for 10 bit / 5 V this is exactly the report's c * 5 / 1023.
  return counts * adc.vref_V / static_cast<double>(adc.max_count());
}

Quantized volts_to_counts(const AdcConfig& adc, double volts) {
  validate(adc);
  if (std::isnan(volts)) throw std::invalid_argument("volts_to_counts: NaN input");
  const double full = static_cast<double>(adc.max_count());
  const double code = std::nearbyint(volts / adc.vref_V * full);
  Quantized q;
  if (code < 0.0) {
    q.counts = 0;
    q.clipped = true;
  } else if (code > full) {
    q.counts = adc.max_count();
    q.clipped = true;
  } else {
    q.counts = static_cast<std::int64_t>(code);
  }
  return q;
}

const char* describe(CountStatus s) {
  switch (s) {
    case CountStatus::ok: return "ok";
    case CountStatus::not_finite: return "ADC count is not a finite number";
    case CountStatus::not_integer: return "ADC count is not an integer";
    case CountStatus::negative: return "ADC count below 0";
    case CountStatus::above_full_scale: return "ADC count above full scale";
  }
  return "unknown";
}

CheckedSample check_counts(const AdcConfig& adc, double counts, const AnalogSensorProfile* sensor, double supply_V) {
  validate(adc);
  CheckedSample s;
  if (!std::isfinite(counts)) {
    s.status = CountStatus::not_finite;
  } else if (counts != std::floor(counts)) {
    s.status = CountStatus::not_integer;
  } else if (counts < 0.0) {
    s.status = CountStatus::negative;
  } else if (counts > static_cast<double>(adc.max_count())) {
    s.status = CountStatus::above_full_scale;
  }
  if (s.status != CountStatus::ok) return s;
  s.volts = counts_to_volts(adc, counts);
  s.at_adc_limit = counts == 0.0 || counts == static_cast<double>(adc.max_count());
  if (sensor != nullptr) s.beyond_swing = beyond_swing(*sensor, s.volts, supply_V);
  return s;
}

}  // namespace memsnav::sensor
