#include "memsnav/io/speccheck_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/channels.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {
namespace {

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options) {
  const std::string spec = path.string();  // a path or any source spec (open_source resolves both)
  SourceOptions so;
  so.check_profile = false;  // a series needs no profile
  so.table_adc_bits = options.adc_bits;
  so.time_policy = options.time_policy;
  so.skip_rows = options.skip_rows;
  so.splits_time_gaps = true;  // the series keeps gap_before (the time policy rate anchors its times anew there)
  if (options.max_gap_s) so.time.max_gap_ns = static_cast<std::int64_t>(std::llround(*options.max_gap_s * 1e9));
  const bool retime = options.time_policy == TimeAxisOptions::Duplicates::rate;
  if (options.rate_hz && retime) {
    so.time_column = options.time_column;  // the times rebuilt from the given rate, the logger's checked
    so.table_rate_hz = options.rate_hz;
  } else if (options.rate_hz) {
    so.time_column = "none";  // a given rate replaces the timestamps
    so.table_rate_hz = options.rate_hz;
  } else {
    so.time_column = options.time_column;
  }
  auto src = open_source(spec, so);
  const std::string file = src->position().file;
  std::vector<std::string> cols;
  for (const auto& c : src->layout().channels) cols.push_back(c.name);
  // With a given rate the time column is a column of the layout: not a candidate channel.
  const bool rate_replaces_time = options.rate_hz && !retime;
  const auto time_col = rate_replaces_time ? memsnav::find_time_column(cols, options.time_column) : std::nullopt;
  std::string channel = options.channel;
  if (channel.empty()) {
    std::vector<std::string> cands;
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (!time_col || i != time_col->index) cands.push_back(cols[i]);
    if (cands.size() != 1) {
      std::string list;
      for (const auto& c : cols) list += (list.empty() ? "" : ", ") + c;
      if (src->info().time_source.rfind("column ", 0) == 0) list = src->time_axis()->field() + ", " + list;
      throw InputError(file, 0, "", "several channels in the file, choose one (columns: " + list + ")");
    }
    channel = cands.front();
  }
  if (!options.unit.empty()) {
    if (!unit_from_string(options.unit)) throw InputError(file, 0, channel, "unknown unit '" + options.unit + "'");
    so.column_units = channel + "=" + options.unit;
    src = open_source(spec, so);
  }
  ChannelSelection sel;
  sel.channels = {channel};
  ChannelStream stream(std::move(src), sel);
  Series s;
  s.file = file;
  s.channel = channel;
  s.unit = stream.channels().front().file_unit;
  s.unit_suffix = std::string(unit_suffix(s.unit));
  s.quantity = channel_quantity(s.channel, s.unit);
  const bool timed = !rate_replaces_time && stream.source().info().time_source.rfind("column ", 0) == 0;
  ChannelColumns block;
  std::int64_t t_first = 0, t_last = 0;
  while (stream.next_block(block)) {
    const std::size_t base = s.values.size();
    if (block.rows() > 0) {
      if (base == 0) t_first = block.t_ns.front();
      t_last = block.t_ns.back();
    }
    s.values.insert(s.values.end(), block.values[0].begin(), block.values[0].end());
    for (const std::uint32_t sat : block.saturated) s.clipped += sat & 1U;
    if (timed) {
      for (std::size_t i = 0; i < block.rows(); ++i) s.t_s.push_back(static_cast<double>(block.t_ns[i]) * 1e-9);
      s.t_line.insert(s.t_line.end(), block.line.begin(), block.line.end());
      for (std::size_t g : block.gap_before) s.gap_before.push_back(base + g);
    }
  }
  const Source& src_done = stream.source();
  const RecordingInfo& info = src_done.info();
  for (const auto& kv : info.extra) s.metadata.push_back(kv);
  if (timed) {
    const TimeAxisCheck* axis = src_done.time_axis();
    s.time_column = axis->field();
    s.gap_threshold_s = static_cast<double>(axis->gap_threshold_ns()) * 1e-9;
    s.bursty_time = axis->bursty();
    if (const RetimeInfo* rt = retime_info(src_done)) s.retime_note = retime_note(*rt);
  } else if (options.rate_hz) {
    s.rate_hz = *options.rate_hz;
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz as given";
  } else if (info.rate_hz > 0.0) {
    s.rate_hz = info.rate_hz;
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz from the file's '# rate_hz:' line";
  } else if (s.values.size() >= 2 && t_last > t_first) {
    // A source with its own clock but no time-column check (a legacy folder's timing.txt): its mean interval.
    s.rate_hz = static_cast<double>(s.values.size() - 1) / (static_cast<double>(t_last - t_first) * 1e-9);
    s.rate_note = "rate " + fmt(s.rate_hz, 4) + " Hz from the source's times (" + info.time_source + "), mean interval";
  }
  if (s.values.size() < 2) throw InputError(file, 0, s.channel, "fewer than 2 samples");
  if (!timed && !(s.rate_hz > 0.0))
    throw InputError(file, 0, "", "no sample rate: no time column, no '# rate_hz:' line, and no rate given");
  return s;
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
