#pragma once
// The two ways to an IIO device behind the IIO source: the sysfs/chardev tree (root=) and libiio.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/io/iio_source.hpp"

namespace memsnav::io::devices {

class IioBackend {
 public:
  virtual ~IioBackend() = default;
  virtual const IioDeviceDesc& desc() const = 0;
  /// Enable exactly these channels (indices into desc().channels, in scan-index order), set the
  /// sampling frequency when given, attach the trigger when named, size the kernel buffer (scans) and
  /// start it.
  virtual void start(const std::vector<std::size_t>& enabled, std::optional<double> rate_hz,
                     const std::string& trigger, std::size_t buffer) = 0;
  /// The device's sampling frequency, Hz, when it has one.
  virtual std::optional<double> sampling_frequency() const = 0;
  /// Wait at most `timeout` for scans; append each scan's raw values (the enabled channels in order)
  /// to `values`. False on timeout. Throws InputError when the device vanished or failed.
  virtual bool read(std::chrono::nanoseconds timeout, std::vector<std::int64_t>& values) = 0;
  /// One raw value of a channel (index into desc().channels) from its in_<id>_raw attribute, without a
  /// buffer. Throws InputError when the device vanished or the read failed.
  virtual std::int64_t read_raw(std::size_t channel) = 0;
};

std::unique_ptr<IioBackend> make_iio_sysfs_backend(const std::string& root, const std::string& device);
std::unique_ptr<IioBackend> make_iio_libiio_backend(const std::string& uri, const std::string& device);

/// "in_voltage0" / "voltage0" -> "voltage0"; the IIO channel type of an id ("voltage0" -> "voltage").
std::string iio_channel_type(const std::string& id);

}  // namespace memsnav::io::devices
