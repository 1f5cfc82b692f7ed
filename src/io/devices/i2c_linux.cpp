// I2cBus on Linux i2c-dev (/dev/i2c-N).
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <algorithm>
#include <array>

#include "memsnav/core/error.hpp"
#include "memsnav/io/i2c_bus.hpp"

namespace memsnav::io {

namespace {

std::string hex_address(std::uint8_t a) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[a >> 4] + digits[a & 15];
}

class LinuxI2cBus final : public I2cBus {
 public:
  explicit LinuxI2cBus(std::string path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      std::string why;
      if (e == ENOENT)
        why = "no such I2C bus (enable it: dtparam=i2c_arm=on in config.txt and the i2c-dev module; list buses with "
              "`i2cdetect -l`)";
      else if (e == EACCES || e == EPERM)
        why = "permission denied (add the user to group i2c)";
      else
        why = std::strerror(e);
      throw InputError(path_, 0, "bus", "cannot open I2C bus " + path_ + ": " + why);
    }
    unsigned long funcs = 0;
    if (::ioctl(fd_, I2C_FUNCS, &funcs) < 0) {
      const int e = errno;
      ::close(fd_);
      throw InputError(path_, 0, "bus", path_ + " is not an I2C adapter (" + std::strerror(e) + ")");
    }
    combined_ = (funcs & I2C_FUNC_I2C) != 0;
  }
  ~LinuxI2cBus() override { ::close(fd_); }
  LinuxI2cBus(const LinuxI2cBus&) = delete;
  LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;

  std::string name() const override { return path_; }

  void write_register(std::uint8_t addr, std::uint8_t reg, std::span<const std::uint8_t> data) override {
    std::array<std::uint8_t, 33> buf{};  // pointer + at most 32 bytes (an SMBus block)
    if (data.size() + 1 > buf.size()) throw std::invalid_argument("I2C register write longer than 32 bytes");
    buf[0] = reg;
    std::copy(data.begin(), data.end(), buf.begin() + 1);
    const std::size_t n = data.size() + 1;
    if (combined_) {
      i2c_msg msg{addr, 0, static_cast<__u16>(n), buf.data()};
      i2c_rdwr_ioctl_data x{&msg, 1};
      if (::ioctl(fd_, I2C_RDWR, &x) < 0) fail(addr, "write to");
      return;
    }
    select(addr);
    if (::write(fd_, buf.data(), n) != static_cast<ssize_t>(n)) fail(addr, "write to");
  }

  void read_register(std::uint8_t addr, std::uint8_t reg, std::span<std::uint8_t> out) override {
    if (combined_) {
      i2c_msg msgs[2] = {{addr, 0, 1, &reg}, {addr, I2C_M_RD, static_cast<__u16>(out.size()), out.data()}};
      i2c_rdwr_ioctl_data x{msgs, 2};
      if (::ioctl(fd_, I2C_RDWR, &x) < 0) fail(addr, "read from");
      return;
    }
    select(addr);
    if (::write(fd_, &reg, 1) != 1) fail(addr, "write to");
    if (::read(fd_, out.data(), out.size()) != static_cast<ssize_t>(out.size())) fail(addr, "read from");
  }

 private:
  void select(std::uint8_t addr) {
    if (::ioctl(fd_, I2C_SLAVE, static_cast<unsigned long>(addr)) < 0) fail(addr, "address");
  }
  [[noreturn]] void fail(std::uint8_t addr, const char* what) const {
    const int e = errno;
    throw I2cError(e, std::string("cannot ") + what + " " + hex_address(addr) + " on " + path_ + ": " +
                          std::strerror(e));
  }

  std::string path_;
  int fd_ = -1;
  bool combined_ = true;
};

}  // namespace

std::unique_ptr<I2cBus> open_linux_i2c_bus(const std::string& bus) {
  const bool number = !bus.empty() && bus.find_first_not_of("0123456789") == std::string::npos && bus.size() < 5;
  if (!number && (bus.empty() || bus.front() != '/'))
    throw InputError(bus, 0, "bus", "expected an I2C bus number (1 for /dev/i2c-1) or a /dev path");
  return std::make_unique<LinuxI2cBus>(number ? "/dev/i2c-" + bus : bus);
}

}  // namespace memsnav::io
