#include "memsnav/io/speccheck_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {
namespace {

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

std::optional<std::size_t> find_time_column(const TableReader& table, const std::string& requested, double& to_s) {
  to_s = 1.0;
  const auto tc = memsnav::find_time_column(table.columns(), requested);
  if (!tc) {
    if (!requested.empty()) return table.require_column(requested);  // throws, listing the columns
    return std::nullopt;
  }
  to_s = tc->ns_per_unit / 1e9;  // exactly 1 for seconds
  return tc->index;
}

double physical_limit(const AllanUnit& unit) {
  if (unit.quantity == "gyro" && unit.to_si > 0.0) return 1e5 / unit.to_si;
  if (unit.quantity == "accel" && unit.to_si > 0.0) return 1e6 / unit.to_si;
  if (unit.label == "counts") return 4294967296.0;
  if (unit.label == "V") return 1e4;
  if (unit.label == "mV") return 1e7;
  return 1e100;
}

void check_physical(double v, double limit, const AllanUnit& unit, const std::string& file, std::size_t line,
                    const std::string& field) {
  if (std::fabs(v) <= limit) return;
  char b[160];
  std::snprintf(b, sizeof b, "value %.6g %s is not physical (|value| > %.6g %s): a corrupt line?", v,
                unit.label.c_str(), limit, unit.label.c_str());
  throw InputError(file, line, field, b);
}

namespace {

// One pass over the table for the chosen columns (slot -> column index, nullopt = absent).
std::vector<std::optional<Series>> read_columns(TableReader& table, const std::vector<std::optional<std::size_t>>& cols_of,
                                                const SeriesReadOptions& options) {
  const std::string file = table.file();
  const auto& cols = table.columns();
  double to_s = 1.0;
  const std::optional<std::size_t> tcol = find_time_column(table, options.time_column, to_s);
  std::optional<int> bits = options.adc_bits;
  if (!bits) {
    if (auto b = table.meta("adc_bits")) bits = static_cast<int>(parse_integer(*b, file, 0, "adc_bits"));
  }
  struct Slot {
    std::size_t col;
    double limit;
    AllanUnit unit;
    bool counts;
  };
  std::vector<std::optional<Series>> out(cols_of.size());
  std::vector<std::pair<std::size_t, Slot>> slots;  // slot index, column
  for (std::size_t k = 0; k < cols_of.size(); ++k) {
    if (!cols_of[k]) continue;
    Series s;
    s.file = file;
    s.metadata = table.metadata();
    s.channel = cols[*cols_of[k]];
    if (tcol) s.time_column = cols[*tcol];
    const std::optional<Unit> u =
        options.unit.empty() ? unit_from_channel_name(s.channel) : unit_from_string(options.unit);
    if (!u && !options.unit.empty()) throw InputError(file, 0, s.channel, "unknown unit '" + options.unit + "'");
    s.unit = u.value_or(Unit::unitless);
    s.unit_suffix = std::string(unit_suffix(s.unit));
    s.quantity = channel_quantity(s.channel, s.unit);
    const auto unit = allan_unit(s.channel, options.unit);
    slots.push_back({k, Slot{*cols_of[k], physical_limit(*unit), *unit, s.unit_suffix == "counts"}});
    out[k] = std::move(s);
  }
  std::vector<double> row, t_s;
  std::vector<std::size_t> t_line;
  std::size_t rows = 0;
  while (table.next(row)) {
    const std::size_t line = table.line_number();
    for (auto& [k, sl] : slots) {
      const double v = row[sl.col];
      const std::string& name = out[k]->channel;
      if (!std::isfinite(v)) throw InputError(file, line, name, "value is not a finite number");
      check_physical(v, sl.limit, sl.unit, file, line, name);
      if (sl.counts) {
        if (v != std::floor(v)) throw InputError(file, line, name, "ADC counts must be integers");
        if (v < 0.0 || (bits && v > static_cast<double>((1LL << *bits) - 1)))
          throw InputError(file, line, name,
                           "ADC count " + fmt(v, 0) + " outside 0.." + (bits ? std::to_string((1LL << *bits) - 1) : "inf"));
      }
      out[k]->values.push_back(v);
    }
    if (tcol) {
      const double t = row[*tcol] * to_s;
      if (!std::isfinite(t)) throw InputError(file, line, cols[*tcol], "time is not a finite number");
      if (!t_s.empty() && !(t > t_s.back()))
        throw InputError(file, line, cols[*tcol],
                         t == t_s.back() ? "duplicated timestamp " + fmt(t, 9) + " s"
                                         : "timestamp goes backwards (" + fmt(t, 9) + " s after " + fmt(t_s.back(), 9) +
                                               " s)");
      t_s.push_back(t);
      t_line.push_back(line);
    }
    ++rows;
  }
  double rate = 0.0;
  std::string note;
  if (options.rate_hz) {
    rate = *options.rate_hz;
    note = "rate " + fmt(rate, 4) + " Hz as given";
  } else if (t_s.empty()) {
    if (auto r = table.meta("rate_hz")) {
      rate = parse_double(*r, file, 0, "rate_hz");
      if (!(rate > 0.0) || !std::isfinite(rate)) throw InputError(file, 0, "rate_hz", "rate must be > 0");
      note = "rate " + fmt(rate, 4) + " Hz from the file's '# rate_hz:' line";
    }
  }
  for (auto& [k, sl] : slots) {
    Series& s = *out[k];
    if (rows < 2) throw InputError(file, 0, s.channel, "fewer than 2 samples");
    if (rate == 0.0 && t_s.empty())
      throw InputError(file, 0, "",
                       "no time column (" + time_column_names() + ") and no '# rate_hz:' line: "
                       "the sample rate must be given");
    s.rate_hz = rate;
    s.rate_note = note;
    s.t_s = t_s;
    s.t_line = t_line;
  }
  return out;
}

}  // namespace

Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options) {
  TableReader table(path);
  const auto& cols = table.columns();
  double to_s = 1.0;
  const std::optional<std::size_t> tcol = find_time_column(table, options.time_column, to_s);
  std::size_t ccol = 0;
  if (options.channel.empty()) {
    std::vector<std::size_t> cands;
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (!tcol || i != *tcol) cands.push_back(i);
    if (cands.size() != 1) {
      std::string list;
      for (const auto& c : cols) list += (list.empty() ? "" : ", ") + c;
      throw InputError(table.file(), 0, "", "several channels in the file, choose one (columns: " + list + ")");
    }
    ccol = cands[0];
  } else {
    ccol = table.require_column(options.channel);
  }
  return *read_columns(table, {ccol}, options).front();
}

std::optional<double> si_scale(const Series& s, const sensor::AnalogSensorProfile* sensor,
                               const std::optional<sensor::AdcConfig>& adc, std::string& why) {
  const UnitInfo info = unit_info(s.unit);
  if (info.physical && (info.quantity == Quantity::acceleration || info.quantity == Quantity::angular_rate)) {
    if (info.si_factor == 1.0) why = "channel already in SI";
    else if (s.unit == Unit::g) why = "g -> m/s^2 (x 9.80665)";
    else why = std::string(info.label) + " -> " + std::string(info.si_label);
    return info.si_factor;
  }
  double v_per_unit = 0.0;
  if (s.unit == Unit::counts) {
    if (!adc) {
      why = "counts: no test-bed profile, spectrum left in counts^2/Hz";
      return std::nullopt;
    }
    v_per_unit = adc->volts_per_count();
    why = "counts -> V (x " + fmt(v_per_unit * 1e3, 4) + " mV/count, " + std::to_string(adc->bits) + "-bit ADC)";
  } else if (s.unit == Unit::V || s.unit == Unit::mV) {
    v_per_unit = info.si_factor;
    why = std::string(info.label);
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
