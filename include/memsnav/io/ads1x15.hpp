#pragma once
// The TI ADS1115 (16 bit) / ADS1015 (12 bit) ADC on raw I2C: the register protocol and the
// "i2c:BUS:ADDR" source. Registers (datasheet SBAS444): pointer 0 = conversion (signed, big-endian;
// ADS1015 left-justified 12 bits), 1 = config. Each channel is one single-shot conversion: write the
// config with OS = 1 (start), MUX = AINk against GND, PGA (full-scale range), MODE = 1 (single shot),
// DR (data rate), comparator off; poll the config until OS reads 1 (idle); read the conversion.
//
// Spec: "i2c:BUS:ADDR[,chip=ads1115|ads1015][,channels=NAME,NAME,...][,rate=HZ][,fsr=V][,units=V|counts]"
//   BUS       1 (-> /dev/i2c-1) or a device path; ADDR 0x48..0x4b (the ADDR pin: GND, VDD, SDA, SCL)
//   channels  names for AIN0, AIN1, ... in order (at most 4; default acc_x,acc_y,gyro_z); the unit is
//             appended (acc_x_V, or acc_x_counts with units=counts)
//   rate      frames per second, Hz (default 100); each frame converts every channel once
//   fsr       full-scale range +-V: 6.144, 4.096 (default), 2.048, 1.024, 0.512, 0.256
// Frames carry the steady-clock time of their first conversion; late frames skip their slots, which
// the stats count as dropped (sequence numbers are slot numbers). A full-scale reading sets the
// frame's saturation bit for that channel.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "memsnav/core/source.hpp"
#include "memsnav/io/i2c_bus.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

enum class Ads1x15Model { ads1115, ads1015 };

namespace ads1x15 {
inline constexpr std::uint8_t kConversionRegister = 0x00;
inline constexpr std::uint8_t kConfigRegister = 0x01;
inline constexpr std::uint16_t kConfigOs = 0x8000;       ///< write: start a conversion; read: 1 = idle
inline constexpr std::uint16_t kConfigSingleShot = 0x0100;
inline constexpr std::uint16_t kConfigComparatorOff = 0x0003;

/// PGA code (0..5) of a full-scale range, V; InputError(where, 0, "fsr", ...) for another value.
std::uint16_t pga_code(double fsr_v, const std::string& where);
/// Data rates of the model by DR code 0..7, samples/s.
const std::vector<double>& data_rates(Ads1x15Model m);
/// The config word of a single-shot conversion of AINk (k 0..3) against GND.
std::uint16_t single_shot_config(int ain, std::uint16_t pga, std::uint16_t dr);
/// Signed counts from the conversion register's two bytes (ADS1015: the 12-bit value, >> 4).
int conversion_counts(Ads1x15Model m, std::uint8_t msb, std::uint8_t lsb);
/// Largest positive count of the model (32767 or 2047).
int max_count(Ads1x15Model m);
}  // namespace ads1x15

struct I2cSourceSpec {
  std::string bus;            ///< as given ("1" or a path)
  std::uint8_t address = 0x48;
  Ads1x15Model model = Ads1x15Model::ads1115;
  std::vector<std::string> channels{"acc_x", "acc_y", "gyro_z"};
  double rate_hz = 100.0;
  double fsr_v = 4.096;
  bool counts = false;        ///< deliver counts instead of volts
  bool operator==(const I2cSourceSpec&) const = default;
};
/// Parse the part after "i2c:". InputError(file = "i2c:" + rest, field = the key) on a bad spec.
I2cSourceSpec parse_i2c_source_spec(const std::string& rest);

/// The source on an open bus (tests: a fake device). Probes the device (reads the config register):
/// InputError naming bus and address when nothing answers. Chooses the slowest data rate that fits
/// rate x channels (InputError when none does).
std::unique_ptr<Source> make_ads1x15_source(std::unique_ptr<I2cBus> bus, const I2cSourceSpec& spec,
                                            const SourceOptions& options = {});

/// "i2c:" in open_source: the parsed spec's /dev/i2c-N opened, the source made.
std::unique_ptr<Source> open_i2c_source(const I2cSourceSpec& spec, const SourceOptions& options);

}  // namespace memsnav::io
