#pragma once
// A directory tree laid out like sysfs/IIO for an ADS1015 behind its kernel driver, with a data file
// standing for /dev/iio:device0 (tests of the iio: source and of the CLI on it).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/core/iio_scan.hpp"
#include "scratch.hpp"

namespace memsnav::test {

namespace fs = std::filesystem;

inline void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text << '\n';
}
inline std::string get(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return s;
}

// An ADS1015 as its kernel driver shows it: three single-ended channels le:s12/16>>4 (2 mV per count,
// +-4.096 V) and the 64-bit timestamp.
struct FakeIioTree {
  test::ScratchDir dir{"iio"};
  fs::path dev = dir.path() / "sys/bus/iio/devices/iio:device0";
  fs::path data = dir.path() / "dev/iio:device0";
  std::vector<std::string> types{"le:s12/16>>4", "le:s12/16>>4", "le:s12/16>>4"};

  FakeIioTree() {
    put(dev / "name", "ads1015");
    put(dev / "sampling_frequency", "1600");
    put(dev / "current_timestamp_clock", "realtime");
    put(dev / "in_voltage_scale", "2.000000000");
    put(dev / "buffer/length", "0");
    put(dev / "buffer/enable", "0");
    put(dev / "trigger/current_trigger", "");
    for (int i = 0; i < 3; ++i) {
      const std::string c = "in_voltage" + std::to_string(i);
      put(dev / "scan_elements" / (c + "_en"), "0");
      put(dev / "scan_elements" / (c + "_index"), std::to_string(i));
      put(dev / "scan_elements" / (c + "_type"), types[static_cast<std::size_t>(i)]);
    }
    put(dev / "scan_elements/in_timestamp_en", "0");
    put(dev / "scan_elements/in_timestamp_index", "3");
    put(dev / "scan_elements/in_timestamp_type", "le:s64/64>>0");
    put(dev / "iio:device0/.keep", "");  // a sub-folder the reader must skip
    fs::create_directories(data.parent_path());
    std::ofstream(data, std::ios::binary | std::ios::trunc);
  }
  std::string root() const { return dir.path().string(); }

  // Append scans of the enabled channels (voltage indices in `chans` + timestamp) to the data file.
  void append(const std::vector<int>& chans, const std::vector<std::pair<std::vector<int>, std::int64_t>>& scans) {
    std::vector<IioScanType> t;
    for (const int c : chans) t.push_back(parse_iio_scan_type(types[static_cast<std::size_t>(c)]));
    t.push_back(parse_iio_scan_type("le:s64/64>>0"));
    std::size_t bytes = 0;
    const auto off = iio_scan_offsets(t, bytes);
    std::ofstream out(data, std::ios::binary | std::ios::app);
    for (const auto& [v, ts] : scans) {
      std::vector<char> b(bytes, 0);
      for (std::size_t k = 0; k < chans.size(); ++k) {
        const auto w = static_cast<std::uint16_t>((v[k] & 0xfff) << 4);
        b[off[k]] = static_cast<char>(w & 0xff);
        b[off[k] + 1] = static_cast<char>(w >> 8);
      }
      for (int i = 0; i < 8; ++i)
        b[off.back() + static_cast<std::size_t>(i)] = static_cast<char>(static_cast<std::uint64_t>(ts) >> (8 * i) & 0xff);
      out.write(b.data(), static_cast<std::streamsize>(b.size()));
    }
  }
};

}  // namespace memsnav::test
