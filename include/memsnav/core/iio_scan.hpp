#pragma once
// The Linux IIO buffer format (Documentation/ABI/testing/sysfs-bus-iio, "scan_elements"): each
// enabled channel of a scan is stored as described by its type string "[be|le]:[s|u]BITS/STORAGE[XREPEAT]>>SHIFT"
// (e.g. "le:s12/16>>4": 12 significant bits, signed, in a little-endian 16-bit word, shifted up by 4).
// Channels follow in scan-index order, each aligned to its own storage size; the scan is padded to
// the largest one. Pure functions: the device sources read the bytes, this turns them into numbers.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav {

struct IioScanType {
  bool big_endian = false;
  bool is_signed = false;
  unsigned bits = 0;          ///< significant bits (1..64)
  unsigned storage_bits = 0;  ///< 8, 16, 32 or 64, >= bits + shift
  unsigned shift = 0;         ///< right shift before masking
  unsigned repeat = 1;        ///< elements per channel in a scan (the "X" form)
  /// Bytes the channel takes in a scan (storage_bits / 8 x repeat).
  std::size_t bytes() const { return storage_bits / 8 * repeat; }
  bool operator==(const IioScanType&) const = default;
};

/// Parse a scan_elements/*_type string. Throws std::invalid_argument naming what is wrong.
IioScanType parse_iio_scan_type(std::string_view text);
/// The canonical text of a type ("le:s12/16>>4").
std::string iio_scan_type_text(const IioScanType& t);

/// Byte offsets of channels in a scan, channels given in scan-index order; `scan_bytes` receives the
/// padded size of one scan.
std::vector<std::size_t> iio_scan_offsets(std::span<const IioScanType> in_index_order, std::size_t& scan_bytes);

/// The value of the first element of a channel stored at `storage` (at least t.storage_bits / 8 bytes):
/// byte order, shift, mask and sign extension applied. Raw counts, before the channel's offset/scale.
std::int64_t iio_scan_decode(const IioScanType& t, const std::uint8_t* storage);

/// Smallest and largest raw value of the type (saturation checks).
std::int64_t iio_scan_min(const IioScanType& t);
std::int64_t iio_scan_max(const IioScanType& t);

}  // namespace memsnav
