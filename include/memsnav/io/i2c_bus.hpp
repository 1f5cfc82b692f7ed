#pragma once
// A small I2C bus interface: register writes and reads of a device at a 7-bit address, enough for
// ADCs without a kernel driver (the report's route, 5.1.2). The Linux implementation talks to
// /dev/i2c-N (i2c-dev) with ioctl(I2C_RDWR) (repeated start between pointer write and read), or with
// ioctl(I2C_SLAVE) + write/read on adapters without I2C_FUNC_I2C; tests put an in-process fake device
// behind the same interface.
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

namespace memsnav::io {

/// A failed bus transfer. `error_code` is the errno value (ENXIO / EREMOTEIO: no acknowledge, EIO: bus
/// error, ENODEV: the adapter vanished, ETIMEDOUT: clock stretched too long).
class I2cError : public std::runtime_error {
 public:
  I2cError(int error_code, const std::string& what) : std::runtime_error(what), code_(error_code) {}
  int error_code() const noexcept { return code_; }

 private:
  int code_;
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// The bus as named to the user ("/dev/i2c-1").
  virtual std::string name() const = 0;
  /// One transfer: register pointer `reg` then `data` (big-endian as the device wants it), to the
  /// device at 7-bit address `addr`. Throws I2cError.
  virtual void write_register(std::uint8_t addr, std::uint8_t reg, std::span<const std::uint8_t> data) = 0;
  /// Write pointer `reg`, then read `out.size()` bytes (a combined transfer where the adapter can).
  /// Throws I2cError.
  virtual void read_register(std::uint8_t addr, std::uint8_t reg, std::span<std::uint8_t> out) = 0;
};

/// Open /dev/i2c-N for BUS "N", or BUS itself when it is a path. InputError(bus path, 0, "bus", ...)
/// for a bus that does not exist (names the overlay / module to enable), permission denied (group i2c)
/// or a file that is not an I2C adapter.
std::unique_ptr<I2cBus> open_linux_i2c_bus(const std::string& bus);

}  // namespace memsnav::io
