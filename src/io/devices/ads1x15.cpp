// The ADS1115 / ADS1015 over raw I2C (see include/memsnav/io/ads1x15.hpp).
#include "memsnav/io/ads1x15.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "device_spec.hpp"
#include "slot_pacer.hpp"
#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace ads1x15 {

std::uint16_t pga_code(double fsr_v, const std::string& where) {
  static const double fsr[] = {6.144, 4.096, 2.048, 1.024, 0.512, 0.256};
  for (std::uint16_t i = 0; i < 6; ++i)
    if (std::abs(fsr[i] - fsr_v) < 1e-6) return i;
  throw InputError(where, 0, "fsr", "full-scale range must be one of 6.144, 4.096, 2.048, 1.024, 0.512, 0.256 V");
}

const std::vector<double>& data_rates(Ads1x15Model m) {
  static const std::vector<double> ads1115{8, 16, 32, 64, 128, 250, 475, 860};
  static const std::vector<double> ads1015{128, 250, 490, 920, 1600, 2400, 3300, 3300};
  return m == Ads1x15Model::ads1115 ? ads1115 : ads1015;
}

std::uint16_t single_shot_config(int ain, std::uint16_t pga, std::uint16_t dr) {
  if (ain < 0 || ain > 3 || pga > 7 || dr > 7) throw std::invalid_argument("ADS1x15 config out of range");
  const auto mux = static_cast<std::uint16_t>(4 + ain);  // 100..111: AINk against GND
  return static_cast<std::uint16_t>(kConfigOs | mux << 12 | pga << 9 | kConfigSingleShot | dr << 5 |
                                    kConfigComparatorOff);
}

int conversion_counts(Ads1x15Model m, std::uint8_t msb, std::uint8_t lsb) {
  const auto raw = static_cast<std::int16_t>(static_cast<std::uint16_t>(msb << 8 | lsb));
  return m == Ads1x15Model::ads1115 ? raw : raw / 16;  // ADS1015: 12 bits left-justified; low nibble is 0
}

int max_count(Ads1x15Model m) { return m == Ads1x15Model::ads1115 ? 32767 : 2047; }

}  // namespace ads1x15

namespace {

std::string hex_address(unsigned a) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[(a >> 4) & 15] + digits[a & 15];
}

std::string short_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Ads1x15Source final : public PollingSource {
 public:
  Ads1x15Source(std::unique_ptr<I2cBus> bus, const I2cSourceSpec& spec, const SourceOptions& options)
      : bus_(std::move(bus)), spec_(spec), pacer_(spec.rate_hz) {
    where_ = "i2c:" + bus_->name() + ":" + hex_address(spec.address);
    pga_ = ads1x15::pga_code(spec.fsr_v, where_);
    choose_data_rate();
    probe();
    for (const auto& c : spec.channels)
      layout_.channels.push_back({c + (spec.counts ? "_counts" : "_V"), spec.counts ? Unit::counts : Unit::V});
    info_.profile = options.testbed;
    info_.rate_hz = spec.rate_hz;
    info_.device = where_ + " " + (spec.model == Ads1x15Model::ads1115 ? "ads1115" : "ads1015");
    info_.time_source = "steady clock at the first conversion of each frame";
    info_.extra.emplace_back("adc", spec.model == Ads1x15Model::ads1115 ? "ads1115" : "ads1015");
    info_.extra.emplace_back("fsr_V", short_number(spec.fsr_v));
    info_.extra.emplace_back("data_rate_sps", std::to_string(static_cast<int>(data_rate_)));
  }

  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }

  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override {
    if (!pacer_.wait(timeout, stats_)) return PollStatus::timeout;
    acquire(out);
    out.seq = pacer_.slot();
    pacer_.advance();
    ++stats_.frames;
    return PollStatus::frame;
  }

 private:
  void choose_data_rate() {
    const auto& rates = ads1x15::data_rates(spec_.model);
    // Twice the conversions needed: room for the bus transfers and the polling of each conversion.
    const double need = 2.0 * spec_.rate_hz * static_cast<double>(spec_.channels.size());
    for (std::uint16_t i = 0; i < rates.size(); ++i) {
      if (rates[i] >= need) {
        dr_ = i;
        data_rate_ = rates[i];
        return;
      }
    }
    const double max_rate = rates.back() / (2.0 * static_cast<double>(spec_.channels.size()));
    throw InputError(where_, 0, "rate",
                     "rate " + short_number(spec_.rate_hz) + " Hz is too high for " +
                         std::to_string(spec_.channels.size()) + " channels (at most " +
                         std::to_string(static_cast<int>(max_rate)) + " Hz)");
  }

  void probe() {
    std::uint8_t b[2];
    try {
      bus_->read_register(spec_.address, ads1x15::kConfigRegister, b);
    } catch (const I2cError& e) {
      const bool nak = e.error_code() == ENXIO || e.error_code() == EREMOTEIO || e.error_code() == EIO;
      throw InputError(where_, 0, "address",
                       (nak ? "no device answers at " + hex_address(spec_.address) + " on " + bus_->name() +
                                  " (check wiring, power and the ADDR pin; `i2cdetect -y BUS`)"
                            : std::string(e.what())));
    }
  }

  // One frame: a single-shot conversion per channel.
  void acquire(Frame& out) {
    out = Frame{};
    out.t_ns = devices::steady_now_ns();
    const int full = ads1x15::max_count(spec_.model);
    const double volts_per_count = spec_.fsr_v / (full + 1.0);
    try {
      for (std::size_t ch = 0; ch < spec_.channels.size(); ++ch) {
        const int counts = convert(static_cast<int>(ch));
        if (counts >= full || counts <= -full - 1) out.saturated |= 1U << ch;
        out.value[ch] = spec_.counts ? counts : counts * volts_per_count;
      }
    } catch (const I2cError& e) {
      const std::string what = e.error_code() == ENODEV ? "the I2C adapter vanished"
                               : (e.error_code() == ENXIO || e.error_code() == EREMOTEIO)
                                   ? "the device stopped answering (no acknowledge)"
                                   : "bus error";
      throw InputError(where_, 0, "", what + " after " + std::to_string(stats_.frames) + " frames: " + e.what());
    }
  }

  int convert(int ain) {
    const std::uint16_t cfg = ads1x15::single_shot_config(ain, pga_, dr_);
    const std::uint8_t w[2] = {static_cast<std::uint8_t>(cfg >> 8), static_cast<std::uint8_t>(cfg & 0xff)};
    bus_->write_register(spec_.address, ads1x15::kConfigRegister, w);
    // A conversion takes 1/DR (datasheet: up to 10 % more with the internal oscillator).
    const auto conversion = std::chrono::nanoseconds(static_cast<std::int64_t>(1.1e9 / data_rate_));
    std::this_thread::sleep_for(conversion);
    std::uint8_t r[2];
    for (int attempt = 0;; ++attempt) {
      bus_->read_register(spec_.address, ads1x15::kConfigRegister, r);
      if (r[0] & 0x80) break;  // OS = 1: idle, the conversion is done
      if (attempt >= 50)
        throw I2cError(ETIMEDOUT, "conversion of AIN" + std::to_string(ain) + " never completed (OS bit stays 0)");
      std::this_thread::sleep_for(conversion / 10);
    }
    bus_->read_register(spec_.address, ads1x15::kConversionRegister, r);
    return ads1x15::conversion_counts(spec_.model, r[0], r[1]);
  }

  std::unique_ptr<I2cBus> bus_;
  I2cSourceSpec spec_;
  std::string where_;
  std::uint16_t pga_ = 1, dr_ = 0;
  double data_rate_ = 0.0;
  Layout layout_;
  RecordingInfo info_;
  devices::SlotPacer pacer_;
};

}  // namespace

I2cSourceSpec parse_i2c_source_spec(const std::string& rest) {
  const std::string where = "i2c:" + rest;
  const auto comma = rest.find(',');
  const std::string head = rest.substr(0, comma);
  const auto colon = head.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == head.size())
    throw InputError(where, 0, "", "expected i2c:BUS:ADDR[,key=value...] (e.g. i2c:1:0x48)");
  I2cSourceSpec s;
  s.bus = head.substr(0, colon);
  const std::string addr = head.substr(colon + 1);
  long a = -1;
  try {
    std::size_t used = 0;
    a = std::stol(addr, &used, 0);
    if (used != addr.size()) a = -1;
  } catch (const std::exception&) {
    a = -1;
  }
  if (a < 0x48 || a > 0x4b)
    throw InputError(where, 0, "address", "'" + addr + "': an ADS1x15 answers at 0x48..0x4b (set by its ADDR pin)");
  s.address = static_cast<std::uint8_t>(a);
  if (comma == std::string::npos) return s;
  for (const auto& [k, v] : devices::split_options(rest.substr(comma + 1), where, {"channels"})) {
    if (k == "chip") {
      if (v == "ads1115") s.model = Ads1x15Model::ads1115;
      else if (v == "ads1015") s.model = Ads1x15Model::ads1015;
      else throw InputError(where, 0, k, "expected ads1115 or ads1015, got '" + v + "'");
    } else if (k == "channels") {
      s.channels = devices::split_list(v);
      if (s.channels.empty() || s.channels.size() > 4) throw InputError(where, 0, k, "1 to 4 names (AIN0..AIN3)");
      for (std::size_t i = 0; i < s.channels.size(); ++i) {
        const std::string& c = s.channels[i];
        if (c.empty() || c.find_first_of(" \t=:") != std::string::npos)
          throw InputError(where, 0, k, "bad channel name '" + c + "'");
        if (std::find(s.channels.begin(), s.channels.begin() + static_cast<std::ptrdiff_t>(i), c) !=
            s.channels.begin() + static_cast<std::ptrdiff_t>(i))
          throw InputError(where, 0, k, "channel name '" + c + "' given twice");
      }
    } else if (k == "rate") {
      s.rate_hz = parse_double(v, where, 0, k);
      if (!(s.rate_hz > 0.0 && s.rate_hz <= 10000.0)) throw InputError(where, 0, k, "must be in (0, 10000] Hz");
    } else if (k == "fsr") {
      s.fsr_v = parse_double(v, where, 0, k);
      ads1x15::pga_code(s.fsr_v, where);
    } else if (k == "units") {
      if (v != "V" && v != "counts") throw InputError(where, 0, k, "expected V or counts");
      s.counts = v == "counts";
    } else {
      throw InputError(where, 0, k, "unknown key (chip, channels, rate, fsr, units)");
    }
  }
  return s;
}

std::unique_ptr<Source> make_ads1x15_source(std::unique_ptr<I2cBus> bus, const I2cSourceSpec& spec,
                                            const SourceOptions& options) {
  if (!bus) throw std::invalid_argument("make_ads1x15_source: no bus");
  return std::make_unique<Ads1x15Source>(std::move(bus), spec, options);
}

std::unique_ptr<Source> open_i2c_source(const I2cSourceSpec& spec, const SourceOptions& options) {
  return make_ads1x15_source(open_linux_i2c_bus(spec.bus), spec, options);
}

}  // namespace memsnav::io
