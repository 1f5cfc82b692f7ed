#pragma once
// Pipeline constants from a test-bed configuration (profiles/testbed-*.yaml, loaded by
// io::load_testbed): ADC bits and reference, accelerometer and gyro sensitivities at typical values.
#include "memsnav/legacy/pipeline.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::legacy {

/// ADC bits/vref from tb.adc; sensitivities from the profiles' typical (nominal) values converted to the
/// report's units (V/g, V/(deg/s)); threshold 0. Throws std::invalid_argument when a sensitivity is
/// missing (NaN) or zero.
Params params_from_testbed(const sensor::TestBedConfig& tb);

}  // namespace memsnav::legacy
