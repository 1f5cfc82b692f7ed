#include "memsnav/io/speccheck_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {
namespace {

bool is_time_column(const std::string& c) { return c == "t_s" || c == "sec" || c == "time_s"; }

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

std::string unit_suffix_of(const std::string& channel) {
  static const char* const known[] = {"counts", "mps2", "radps", "dps", "mg", "g", "V", "mV", "degC", "K", "C"};
  const auto p = channel.rfind('_');
  if (p == std::string::npos) return "";
  const std::string suf = channel.substr(p + 1);
  for (const char* k : known)
    if (suf == k) return suf;
  return "";
}

Quantity quantity_of(const std::string& channel) {
  const std::string suf = unit_suffix_of(channel);
  if (channel.find("temp") != std::string::npos || suf == "degC" || suf == "K" || suf == "C")
    return Quantity::temperature;
  if (suf == "g" || suf == "mg" || suf == "mps2") return Quantity::acceleration;
  if (suf == "dps" || suf == "radps") return Quantity::angular_rate;
  if (channel.rfind("acc", 0) == 0) return Quantity::acceleration;
  if (channel.rfind("gyro", 0) == 0) return Quantity::angular_rate;
  if (suf == "V" || suf == "mV") return Quantity::voltage;
  return Quantity::unknown;
}

Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options) {
  TableReader table(path);
  Series s;
  s.file = table.file();
  s.metadata = table.metadata();
  const auto& cols = table.columns();
  std::optional<std::size_t> tcol;
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (is_time_column(cols[i])) tcol = i;
  std::size_t ccol = 0;
  if (options.channel.empty()) {
    std::vector<std::size_t> cands;
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (!tcol || i != *tcol) cands.push_back(i);
    if (cands.size() != 1) {
      std::string list;
      for (const auto& c : cols) list += (list.empty() ? "" : ", ") + c;
      throw InputError(s.file, 0, "", "several channels in the file, choose one with --channel (columns: " + list + ")");
    }
    ccol = cands[0];
  } else {
    ccol = table.require_column(options.channel);
  }
  s.channel = cols[ccol];
  s.unit_suffix = unit_suffix_of(s.channel);
  s.quantity = quantity_of(s.channel);
  const bool counts = s.unit_suffix == "counts";
  std::optional<int> bits = options.adc_bits;
  if (!bits) {
    if (auto b = table.meta("adc_bits")) bits = static_cast<int>(parse_integer(*b, s.file, 0, "adc_bits"));
  }
  std::vector<double> row;
  while (table.next(row)) {
    const std::size_t line = table.line_number();
    const double v = row[ccol];
    if (!std::isfinite(v)) throw InputError(s.file, line, s.channel, "value is not a finite number");
    if (counts) {
      if (v != std::floor(v)) throw InputError(s.file, line, s.channel, "ADC counts must be integers");
      if (v < 0.0 || (bits && v > static_cast<double>((1LL << *bits) - 1)))
        throw InputError(s.file, line, s.channel,
                         "ADC count " + fmt(v, 0) + " outside 0.." + (bits ? std::to_string((1LL << *bits) - 1) : "inf"));
    }
    if (tcol) {
      const double t = row[*tcol];
      if (!std::isfinite(t)) throw InputError(s.file, line, cols[*tcol], "time is not a finite number");
      if (!s.t_s.empty() && !(t > s.t_s.back()))
        throw InputError(s.file, line, cols[*tcol],
                         t == s.t_s.back() ? "duplicated timestamp " + fmt(t, 9) + " s"
                                           : "timestamp goes backwards (" + fmt(t, 9) + " s after " +
                                                 fmt(s.t_s.back(), 9) + " s)");
      s.t_s.push_back(t);
    }
    s.values.push_back(v);
  }
  if (s.values.size() < 2) throw InputError(s.file, 0, s.channel, "fewer than 2 samples");

  if (options.rate_hz) {
    if (!(*options.rate_hz > 0.0) || !std::isfinite(*options.rate_hz))
      throw InputError("<command line>", 0, "--rate", "sample rate must be a positive number of Hz");
    s.rate_hz = *options.rate_hz;
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz as given";
  } else if (!s.t_s.empty()) {
    const double span = s.t_s.back() - s.t_s.front();
    s.rate_hz = static_cast<double>(s.t_s.size() - 1) / span;
    std::vector<double> dt(s.t_s.size() - 1);
    for (std::size_t i = 1; i < s.t_s.size(); ++i) dt[i - 1] = s.t_s[i] - s.t_s[i - 1];
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    const double median = dt[dt.size() / 2];
    const double mean = span / static_cast<double>(s.t_s.size() - 1);
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz from the mean interval " + fmt(mean * 1e3, 3) + " ms of column " +
                  cols[*tcol];
    if (std::fabs(median - mean) > 0.2 * mean)
      s.rate_note += " (timestamps are bursty: median interval " + fmt(median * 1e3, 3) +
                     " ms; samples are treated as uniformly spaced at the mean rate)";
  } else if (auto r = table.meta("rate_hz")) {
    s.rate_hz = parse_double(*r, s.file, 0, "rate_hz");
    if (!(s.rate_hz > 0.0)) throw InputError(s.file, 0, "rate_hz", "rate must be > 0");
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz from the file's '# rate_hz:' line";
  } else {
    throw InputError(s.file, 0, "", "no time column (t_s/sec), no '# rate_hz:' line: give the rate with --rate HZ");
  }
  return s;
}

std::optional<double> si_scale(const Series& s, const sensor::AnalogSensorProfile* sensor,
                               const std::optional<sensor::AdcConfig>& adc, std::string& why) {
  const std::string& u = s.unit_suffix;
  if (u == "mps2" || u == "radps") {
    why = "channel already in SI";
    return 1.0;
  }
  if (u == "g") {
    why = "g -> m/s^2 (x 9.80665)";
    return units::g_to_mps2(1.0);
  }
  if (u == "mg") {
    why = "mg -> m/s^2";
    return units::mg_to_mps2(1.0);
  }
  if (u == "dps") {
    why = "deg/s -> rad/s";
    return units::dps_to_radps(1.0);
  }
  double v_per_unit = 0.0;
  if (u == "counts") {
    if (!adc) {
      why = "counts: no test-bed profile, spectrum left in counts^2/Hz";
      return std::nullopt;
    }
    v_per_unit = adc->volts_per_count();
    why = "counts -> V (x " + fmt(v_per_unit * 1e3, 4) + " mV/count, " + std::to_string(adc->bits) + "-bit ADC)";
  } else if (u == "V" || u == "mV") {
    v_per_unit = u == "V" ? 1.0 : 1e-3;
    why = u;
  } else {
    why = "unit of channel unknown: spectrum left in (file unit)^2/Hz";
    return std::nullopt;
  }
  if (!sensor || !sensor->sensitivity_V_per_si.has_typ()) {
    why += "; no sensor profile with a sensitivity: spectrum left in V^2/Hz";
    return std::nullopt;
  }
  const double sens = sensor->sensitivity_V_per_si.nominal();
  why += " -> SI by the " + sensor->name + " typical sensitivity";
  return v_per_unit / sens;
}

}  // namespace memsnav::io
