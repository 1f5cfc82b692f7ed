#pragma once
// Linux IIO devices (ADCs such as the ADS1015/ADS1115 or MCP3008 with their kernel drivers, IMUs with
// IIO drivers) as a Source: buffered reads with the kernel timestamp channel, or raw reads paced by
// the steady clock for drivers without a buffer.
//
// Spec: "iio:DEVICE[,channels=[NAME:]CH,...][,rate=HZ][,trigger=NAME][,mode=buffer|raw][,root=DIR][,uri=URI][,buffer=N]"
//   DEVICE    the IIO device id ("iio:device0"), its number ("0") or its name ("ads1015")
//   channels  scan elements to read, libiio ids (voltage0, accel_x, ...; "in_" prefix accepted), each
//             optionally renamed (acc_x:voltage0). Default: every input scan element but the timestamp.
//   rate      sampling_frequency to set, Hz (default: leave the device's)
//   trigger   IIO trigger to attach (trigger/current_trigger), e.g. an hrtimer trigger for ADCs such as
//             the ADS1015/ADS1115 whose driver samples on a trigger (default: leave the device's)
//   mode      buffer (kernel buffer + timestamps) or raw (one in_*_raw read per channel per frame, paced
//             by the steady clock at rate=; for drivers without a buffer such as the MCP3008's mcp320x).
//             Default: buffer when the device has scan elements, else raw
//   root      read a directory laid out like the kernel's instead of the system: ROOT/sys/bus/iio/
//             devices/iio:deviceN/{name,sampling_frequency,buffer/,scan_elements/} and the data
//             ROOT/dev/iio:deviceN (tests; on a board root=/ reads the kernel ABI without libiio)
//   uri       libiio context URI (ip:HOST for a remote iiod, ...); default: libiio's local context
//   buffer    kernel buffer length, scans (default: 0.5 s of data, at least 64)
// Without root=, the device is opened through libiio (iio_create_local_context or uri=), channels
// are converted with iio_channel_convert; with root=, the same bytes are decoded by the pure decoder
// of core/iio_scan.hpp. Values: with a scale from the driver, SI-style units of the IIO ABI
// ((raw + offset) x scale: voltage -> mV, accel -> m/s^2, anglvel -> rad/s, temp -> degC, magn ->
// gauss, pressure -> hPa), names NAME_<unit>; otherwise raw counts (NAME_counts). Times: the
// timestamp channel (CLOCK_MONOTONIC where the device lets us set current_timestamp_clock), else the
// steady clock when a block of scans arrives.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "memsnav/core/iio_scan.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

struct IioChannelSelect {
  std::string name;     ///< memsnav name stem ("acc_x"); the IIO id when not renamed
  std::string channel;  ///< IIO channel id ("voltage0")
  bool operator==(const IioChannelSelect&) const = default;
};

struct IioSourceSpec {
  std::string device;
  std::vector<IioChannelSelect> channels;  ///< empty: all
  std::optional<double> rate_hz;
  std::string root;                        ///< "" = libiio
  std::string uri;                         ///< libiio context URI ("" = local)
  std::string trigger;                     ///< trigger name to attach ("" = leave as is)
  std::string mode;                        ///< "buffer", "raw" or "" (automatic)
  std::size_t buffer = 0;                  ///< scans; 0 = automatic
  bool operator==(const IioSourceSpec&) const = default;
};
/// Parse the part after "iio:". InputError(file = "iio:" + rest, field = the key) on a bad spec.
IioSourceSpec parse_iio_source_spec(const std::string& rest);

/// One scan element of a device.
struct IioChannelDesc {
  std::string id;                 ///< libiio id: "voltage0", "accel_x", "timestamp"
  long index = 0;                 ///< scan index
  IioScanType type;
  std::optional<double> scale;    ///< (raw + offset) x scale in the ABI unit; nullopt: none
  double offset = 0.0;
  bool buffered = true;           ///< a scan element; false: only in_<id>_raw (type and index unknown)
};
struct IioDeviceDesc {
  std::string id;    ///< "iio:device0"
  std::string name;  ///< driver's name ("ads1015")
  std::vector<IioChannelDesc> channels;  ///< input scan elements by scan index, then raw-only channels
};

/// The device as a directory tree laid out like sysfs shows it (root = the filesystem root stand-in).
/// InputError naming the device when there is no such device, with the devices there are.
IioDeviceDesc describe_iio_sysfs(const std::string& root, const std::string& device);
/// The device through libiio: `uri` "" = iio_create_local_context(), else iio_create_context_from_uri
/// ("xml:FILE" too). InputError naming the device when the context cannot be made (no IIO devices on
/// the system) or has no such device.
IioDeviceDesc describe_iio_libiio(const std::string& uri, const std::string& device);
/// libiio's conversion (iio_channel_convert) of one stored element of a channel, as a signed integer:
/// lets tests hold the core decoder to libiio's on the same bytes.
std::int64_t libiio_convert(const std::string& uri, const std::string& device, const std::string& channel,
                            std::span<const std::uint8_t> storage);

/// "iio:" in open_source: the parsed spec's device opened (libiio, or the sysfs-laid-out tree of root=).
std::unique_ptr<Source> open_iio_source(const IioSourceSpec& spec, const SourceOptions& options);

}  // namespace memsnav::io
