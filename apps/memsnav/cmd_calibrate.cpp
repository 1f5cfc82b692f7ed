// `memsnav calibrate ...`: the report's calibration steps (5.2.1, 6.2, 6.7) on recordings, with the
// results optionally saved in the versioned calibration store. Formulas and formats:
// docs/calibration-basic.md.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "memsnav/calib/basic.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/sample.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/table_reader.hpp"
#include "memsnav/sensor/adc.hpp"
#include "memsnav/sensor/analog.hpp"

namespace {
namespace io = memsnav::io;
namespace sensor = memsnav::sensor;
namespace calib = memsnav::calib;
using nlohmann::json;
using memsnav::InputError;

/// A recording in memory: the project's CSV (t_s + unit-suffixed channels, '#' metadata) or a legacy
/// file with one number per line (one channel named `legacy_channel`, counts).
struct Recording {
  std::string file;
  memsnav::Layout layout;
  std::vector<memsnav::Frame> frames;
};

Recording read_recording(const std::string& path, const sensor::TestBedConfig& tb, const std::string& legacy_channel) {
  io::TableReader r(path);
  Recording rec;
  rec.file = r.file();
  const auto& cols = r.columns();
  std::optional<std::size_t> t_col;
  std::vector<std::size_t> src_col;
  if (!r.has_header()) {
    if (cols.size() != 1)
      throw InputError(rec.file, 0, "", "no header line: only a legacy file with one number per line is accepted "
                                        "(the project's CSV starts with 't_s,<channel>_<unit>,...')");
    rec.layout.channels.push_back({legacy_channel, memsnav::unit_from_channel_name(legacy_channel).value_or(memsnav::Unit::counts)});
    src_col.push_back(0);
  } else {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == "t_s") {
        t_col = i;
        continue;
      }
      const auto u = memsnav::unit_from_channel_name(cols[i]);
      if (!u) throw InputError(rec.file, 1, cols[i], "column name has no unit suffix (_counts, _V, _mV, ...)");
      if (rec.layout.size() >= memsnav::kMaxChannels) throw InputError(rec.file, 1, cols[i], "more than 16 channels");
      rec.layout.channels.push_back({cols[i], *u});
      src_col.push_back(i);
    }
    if (!t_col) throw InputError(rec.file, 1, "t_s", "missing time column t_s");
  }
  const auto sensor_of = [&](const std::string& ch) -> const sensor::AnalogSensorProfile* {
    if (ch.rfind("acc_", 0) == 0) return &tb.accelerometer;
    if (ch.rfind("gyro_", 0) == 0 && ch.find("temp") == std::string::npos) return &tb.gyroscope;
    return nullptr;
  };
  std::vector<double> row;
  std::size_t n = 0;
  while (r.next(row)) {
    memsnav::Frame f;
    if (t_col) {
      f.t_ns = memsnav::seconds_to_ns(row[*t_col]);
      if (!rec.frames.empty() && f.t_ns <= rec.frames.back().t_ns)
        throw InputError(rec.file, r.line_number(), "t_s",
                         f.t_ns == rec.frames.back().t_ns ? "duplicated timestamp" : "timestamp goes backwards");
    } else {
      f.t_ns = static_cast<std::int64_t>(n) * memsnav::seconds_to_ns(tb.sample_interval_s);
    }
    for (std::size_t c = 0; c < src_col.size(); ++c) {
      const double v = row[src_col[c]];
      const auto& info = rec.layout.channels[c];
      if (info.unit == memsnav::Unit::counts) {
        const auto chk = sensor::check_counts(tb.adc, v, sensor_of(info.name));
        if (chk.status != sensor::CountStatus::ok)
          throw InputError(rec.file, r.line_number(), info.name,
                           fmt::format("{} ({:.10g}; {}-bit ADC: 0..{})", sensor::describe(chk.status), v, tb.adc.bits,
                                       tb.adc.max_count()));
        if (chk.saturated()) f.saturated |= 1U << c;
      }
      f.value[c] = v;
    }
    rec.frames.push_back(f);
    ++n;
  }
  if (rec.frames.empty()) throw InputError(rec.file, 0, "", "recording has no samples");
  return rec;
}

/// Mean of one channel (in volts) over the first `points` frames (0 = all).
calib::ChannelBias channel_mean(const Recording& rec, const std::string& channel, int points, const sensor::AdcConfig& adc) {
  if (!rec.layout.find(channel)) {
    std::string avail;
    for (const auto& c : rec.layout.channels) avail += (avail.empty() ? "" : ", ") + c.name;
    throw InputError(rec.file, 1, channel, "no such channel (available: " + avail + ")");
  }
  const std::size_t n = points > 0 ? static_cast<std::size_t>(points) : rec.frames.size();
  if (n > rec.frames.size())
    throw InputError(rec.file, 0, channel, fmt::format("needs {} samples, recording has {}", n, rec.frames.size()));
  auto b = calib::average_channel(rec.frames, rec.layout, channel, {0, n}, adc);
  if (std::isnan(b.mean_V)) throw InputError(rec.file, 1, channel, "channel is not a voltage (_counts, _V or _mV)");
  return b;
}

/// Mean of the measured supply (channel supply_V) over the first `points` frames, NaN without one.
double mean_supply_V(const Recording& rec, int points) {
  const auto idx = rec.layout.find("supply_V");
  if (!idx) return sensor::kNaN;
  const std::size_t n = points > 0 ? std::min<std::size_t>(static_cast<std::size_t>(points), rec.frames.size()) : rec.frames.size();
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = rec.frames[i].value[*idx];
    if (!(v > 0.0)) throw InputError(rec.file, 0, "supply_V", "supply voltage must be > 0");
    sum += v;
  }
  return sum / static_cast<double>(n);
}

std::string axis_of(const std::string& channel) {
  const auto us = channel.rfind('_');
  return us == std::string::npos ? channel : channel.substr(0, us);
}

struct StoreArgs {
  std::string dir;
  std::string serial;
  void add(CLI::App* c) {
    c->add_option("--store", dir, "Save the result in this calibration store folder (<DIR>/<serial>/<stamp>_<method>.yaml)");
    c->add_option("--serial", serial, "Sensor/unit serial for --store ([A-Za-z0-9._-])");
  }
  /// Saves when --store was given; returns the id ("" otherwise).
  std::string save(io::CalibrationRecord rec) const {
    if (dir.empty()) return "";
    if (serial.empty()) throw InputError("<command line>", 0, "--serial", "--store needs --serial");
    rec.sensor_serial = serial;
    return io::CalibrationStore(dir).save(rec);
  }
};

void print_json_or(bool as_json, const json& j, const std::string& text, const std::string& id) {
  if (as_json) {
    json out = j;
    if (!id.empty()) out["stored_id"] = id;
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << text;
    if (!id.empty()) std::cout << "stored: " << id << "\n";
  }
}

// Common options of the recording-based subcommands.
struct RecArgs {
  std::string testbed = "testbed-2007";
  bool as_json = false;
  StoreArgs store;
  void add(CLI::App* c) {
    c->add_option("--testbed", testbed, "Test-bed file giving the ADC (bits, vref) and sensors (default testbed-2007)");
    c->add_flag("--json", as_json, "Print one JSON object (SI/unit-suffixed keys) instead of text");
    store.add(c);
  }
};

void cmd_bias(CLI::App& parent) {
  struct A : RecArgs {
    std::string file;
    int points = 0;
    bool same_window = false;
    std::string legacy_channel = "gyro_z_counts";
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("bias",
                                  "Report 5.2.1/5.3 step 1: average N still samples per channel, gyro first (frames 0..N-1), "
                                  "then the accelerometers (frames N..2N-1). Prints each bias in counts and V");
  c->add_option("FILE", a->file, "Still recording: CSV t_s,acc_x_counts,acc_y_counts,gyro_z_counts (or one number per line)")
      ->required();
  c->add_option("--points", a->points, "Samples averaged per channel (default: the test bed's calibration_points, 50)")
      ->check(CLI::PositiveNumber);
  c->add_flag("--same-window", a->same_window, "Average all channels over the same first N frames");
  c->add_option("--channel", a->legacy_channel, "Channel name for a legacy one-number-per-line file (default gyro_z_counts)");
  a->add(c);
  c->callback([a] {
    const auto tb = io::load_testbed(a->testbed);
    const Recording rec = read_recording(a->file, tb, a->legacy_channel);
    const int n = a->points > 0 ? a->points : tb.calibration_points;
    std::vector<calib::ChannelBias> out;
    if (rec.layout.size() == 1) {
      out.push_back(channel_mean(rec, rec.layout.channels[0].name, n, tb.adc));
    } else {
      try {
        const auto rb = calib::report_bias(rec.frames, rec.layout, n, !a->same_window, {}, tb.adc);
        out = {rb.gyro, rb.acc_x, rb.acc_y};
      } catch (const std::invalid_argument& e) {
        throw InputError(rec.file, 0, "", e.what());
      }
    }
    io::CalibrationRecord cr;
    cr.profile = tb.name;
    cr.method = "bias-average";
    cr.sources.push_back(io::describe_source(a->file, "still"));
    json j = json::array();
    std::string text;
    for (const auto& b : out) {
      const std::string ax = axis_of(b.channel);
      const auto unit = rec.layout.channels[*rec.layout.find(b.channel)].unit;
      const double to_V = unit == memsnav::Unit::counts ? tb.adc.volts_per_count() : unit == memsnav::Unit::mV ? 1e-3 : 1.0;
      const double std_V = b.stddev * to_V;
      cr.parameters.emplace_back(ax + "_bias_V", b.mean_V);
      cr.parameters.emplace_back(ax + "_bias_std_V", std_V);
      cr.parameters.emplace_back(ax + "_window_first", static_cast<double>(b.used.begin));
      cr.parameters.emplace_back(ax + "_window_count", static_cast<double>(b.used.size()));
      j.push_back({{"channel", b.channel}, {"mean", b.mean}, {"mean_V", b.mean_V}, {"std", b.stddev}, {"std_V", std_V},
                   {"first", b.used.begin}, {"count", b.used.size()}, {"saturated", b.saturated}});
      text += fmt::format("{:<16} frames {:>5}..{:<5} mean {:.4f} {} = {:.6f} V  (std {:.3f} mV){}\n", b.channel,
                          b.used.begin, b.used.end - 1, b.mean, rec.layout.channels[*rec.layout.find(b.channel)].name.substr(ax.size() + 1),
                          b.mean_V, std_V * 1e3, b.saturated ? fmt::format(", {} saturated", b.saturated) : "");
    }
    cr.notes.push_back(fmt::format("{} samples per channel{}", n, a->same_window ? ", same window" : ", gyro first then accelerometers"));
    const std::string id = a->store.save(cr);
    print_json_or(a->as_json, json{{"method", "bias-average"}, {"points", n}, {"channels", j}}, text, id);
  });
}

void cmd_tumble(CLI::App& parent) {
  struct A : RecArgs {
    std::string plus, minus, channel = "acc_x_counts";
    int points = 0;
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("tumble",
                                  "Report 5.2.1 +-1 g: SF = (V+g - V-g)/2 (V/g), B = (V+g + V-g)/2 (V) from two still recordings");
  c->add_option("--plus", a->plus, "Recording with the axis reading +1 g")->required();
  c->add_option("--minus", a->minus, "Recording with the axis turned 180 deg (reading -1 g)")->required();
  c->add_option("--channel", a->channel, "Channel to calibrate (default acc_x_counts)");
  c->add_option("--points", a->points, "Average only the first N samples of each file (default all)")->check(CLI::PositiveNumber);
  a->add(c);
  c->callback([a] {
    const auto tb = io::load_testbed(a->testbed);
    const Recording rp = read_recording(a->plus, tb, a->channel);
    const Recording rm = read_recording(a->minus, tb, a->channel);
    const auto p = channel_mean(rp, a->channel, a->points, tb.adc);
    const auto m = channel_mean(rm, a->channel, a->points, tb.adc);
    auto r = calib::tumble_1g(p.mean_V, m.mean_V);
    // Ratiometric part with a measured supply: refer SF and B to the profile's nominal supply so they
    // compare with the data sheet and apply at any later supply (analog.hpp correct_for_supply).
    const double vs_p = mean_supply_V(rp, a->points), vs_m = mean_supply_V(rm, a->points);
    const double vs = 0.5 * (vs_p + vs_m);
    const bool corrected = !std::isnan(vs);
    if (corrected) {
      const double g0 = memsnav::units::kStandardGravity;
      const sensor::Transfer at_vs{r.bias_V, r.sf_V_per_g / g0};
      const auto nom = sensor::correct_for_supply(tb.accelerometer, at_vs, vs, tb.accelerometer.supply_nominal_V);
      r.bias_V = nom.zero_V;
      r.sf_V_per_g = nom.sensitivity_V_per_si * g0;
    }
    const auto& s = tb.accelerometer.sensitivity_V_per_si;
    const double g = memsnav::units::kStandardGravity;
    const bool sf_ok = s.within(std::fabs(r.sf_V_per_g) / g);  // a reversed mounting gives a negative SF
    const bool b_ok = tb.accelerometer.zero_V.within(r.bias_V);
    const std::string ax = axis_of(a->channel);
    io::CalibrationRecord cr;
    cr.profile = tb.name;
    cr.method = "tumble-1g";
    cr.sources = {io::describe_source(a->plus, "plus_1g"), io::describe_source(a->minus, "minus_1g")};
    cr.parameters = {{ax + "_sf_V_per_g", r.sf_V_per_g}, {ax + "_bias_V", r.bias_V},
                     {ax + "_v_plus_g_V", p.mean_V}, {ax + "_v_minus_g_V", m.mean_V}};
    if (corrected) {
      cr.parameters.emplace_back("supply_measured_V", vs);
      cr.parameters.emplace_back("supply_reference_V", tb.accelerometer.supply_nominal_V);
      cr.notes.push_back("SF and bias referred to the nominal supply from the measured supply_V channel");
    }
    const std::string id = a->store.save(cr);
    const std::string text = fmt::format(
        "V+g = {:.6f} V, V-g = {:.6f} V\nSF = {:.6f} V/g ({:.2f} mV/g, datasheet {:.0f}..{:.0f}: {})\n"
        "B  = {:.6f} V (datasheet {:.3g}..{:.3g} V: {}){}\n",
        p.mean_V, m.mean_V, r.sf_V_per_g, r.sf_V_per_g * 1e3, s.min * g * 1e3, s.max * g * 1e3, sf_ok ? "within" : "OUTSIDE",
        r.bias_V, tb.accelerometer.zero_V.min, tb.accelerometer.zero_V.max, b_ok ? "within" : "OUTSIDE",
        corrected ? fmt::format("\n(referred from the measured supply {:.4f} V to {:.4g} V)", vs, tb.accelerometer.supply_nominal_V) : "");
    print_json_or(a->as_json,
                  json{{"channel", a->channel}, {"v_plus_g_V", p.mean_V}, {"v_minus_g_V", m.mean_V},
                       {"sf_V_per_g", r.sf_V_per_g}, {"sf_V_per_mps2", r.sf_V_per_mps2()}, {"bias_V", r.bias_V},
                       {"sf_within_datasheet", sf_ok}, {"bias_within_datasheet", b_ok},
                       {"supply_measured_V", corrected ? json(vs) : json(nullptr)}},
                  text, id);
  });
}

void cmd_gyro_rate(CLI::App& parent) {
  struct A : RecArgs {
    std::string still, rotating, channel = "gyro_z_counts";
    double rate_dps = 0.0;
    int points = 0;
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("gyro-rate",
                                  "Report 6.7.5: gyro sensitivity S = (V_rot - V_still)/rate from a still and a rate-table recording");
  c->add_option("--still", a->still, "Recording at rest")->required();
  c->add_option("--rotating", a->rotating, "Recording on the rate table at the known rate")->required();
  c->add_option("--rate-dps", a->rate_dps, "Table rate, deg/s (clockwise positive; the report's Table 13 used -2)")->required();
  c->add_option("--channel", a->channel, "Gyro channel (default gyro_z_counts)");
  c->add_option("--points", a->points, "Average only the first N samples of each file (default all)")->check(CLI::PositiveNumber);
  a->add(c);
  c->callback([a] {
    if (a->rate_dps == 0.0 || !std::isfinite(a->rate_dps)) throw InputError("<command line>", 0, "--rate-dps", "must be non-zero");
    const auto tb = io::load_testbed(a->testbed);
    const auto s = channel_mean(read_recording(a->still, tb, a->channel), a->channel, a->points, tb.adc);
    const auto r = channel_mean(read_recording(a->rotating, tb, a->channel), a->channel, a->points, tb.adc);
    const double S = calib::gyro_sensitivity_V_per_radps(s.mean_V, r.mean_V, memsnav::units::dps_to_radps(a->rate_dps));
    const double S_mV_dps = S * 1e3 * memsnav::units::kPi / 180.0;
    const auto& ds = tb.gyroscope.sensitivity_V_per_si;
    const bool ok = ds.within(S);
    const std::string ax = axis_of(a->channel);
    io::CalibrationRecord cr;
    cr.profile = tb.name;
    cr.method = "gyro-rate";
    cr.sources = {io::describe_source(a->still, "still"), io::describe_source(a->rotating, "rotating")};
    cr.parameters = {{ax + "_sf_mV_per_dps", S_mV_dps}, {ax + "_null_V", s.mean_V}, {ax + "_rate_dps", a->rate_dps},
                     {ax + "_v_rotating_V", r.mean_V}};
    const std::string id = a->store.save(cr);
    const double k = 1e3 * memsnav::units::kPi / 180.0;
    const std::string text = fmt::format(
        "still {:.6f} V, rotating at {:.6g} deg/s {:.6f} V, difference {:.6f} V\n"
        "sensitivity = {:.4f} mV/deg/s (datasheet {:.4g}..{:.4g}: {})\n",
        s.mean_V, a->rate_dps, r.mean_V, r.mean_V - s.mean_V, S_mV_dps, ds.min * k, ds.max * k, ok ? "within" : "OUTSIDE");
    print_json_or(a->as_json,
                  json{{"channel", a->channel}, {"v_still_V", s.mean_V}, {"v_rotating_V", r.mean_V}, {"rate_dps", a->rate_dps},
                       {"sensitivity_mV_per_dps", S_mV_dps}, {"sensitivity_V_per_radps", S}, {"within_datasheet", ok}},
                  text, id);
  });
}

void cmd_rnull(CLI::App& parent) {
  struct A {
    double v0 = 0.0, v1 = 2.5, rout_kohm = 180.0, vref = 2.5;
    bool as_json = false;
    StoreArgs store;
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("rnull", "Report 6.7.4 null-adjust resistor R_NULL = V_ref * R_OUT / (V_NULL0 - V_NULL1)");
  c->add_option("--null0-V", a->v0, "Measured null without adjustment, V (the report's unit: 2.57)")->required();
  c->add_option("--null1-V", a->v1, "Wanted null, V (default 2.5)");
  c->add_option("--rout-kohm", a->rout_kohm, "R_OUT, kohm (default 180, ADXRS150)")->check(CLI::PositiveNumber);
  c->add_option("--vref-V", a->vref, "Reference in the formula, V (default 2.5)")->check(CLI::PositiveNumber);
  c->add_flag("--json", a->as_json, "Print JSON");
  a->store.add(c);
  c->callback([a] {
    if (a->v0 == a->v1) throw InputError("<command line>", 0, "--null1-V", "equals --null0-V: no adjustment needed");
    const auto r = calib::null_adjust_resistor(a->v0, a->v1, a->rout_kohm * 1e3, a->vref);
    io::CalibrationRecord cr;
    cr.method = "null-resistor";
    cr.parameters = {{"gyro_z_null0_V", a->v0}, {"gyro_z_null1_V", a->v1}, {"r_null_Mohm", r.R_ohm * 1e-6},
                     {"r_null_to_supply", r.to_supply ? 1.0 : 0.0}};
    const std::string id = a->store.save(cr);
    print_json_or(a->as_json,
                  json{{"null0_V", a->v0}, {"null1_V", a->v1}, {"R_null_ohm", r.R_ohm}, {"connect_to", r.to_supply ? "supply" : "ground"}},
                  fmt::format("R_NULL = {:.4g} Mohm from SUMJ (pin 3) to {} (null {:.4g} V -> {:.4g} V)\n", r.R_ohm * 1e-6,
                              r.to_supply ? "the supply (null decreases)" : "ground (null increases)", a->v0, a->v1),
                  id);
  });
}

void cmd_capacitor(CLI::App& parent) {
  struct A {
    std::string profile;
    double f = 0.0;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("capacitor", "Report 6.2: output capacitor for a wanted bandwidth, C = 1/(2 pi R f)");
  c->add_option("--profile", a->profile, "Sensor profile (adxl203, adxrs150, ... or a .yaml path)")->required();
  c->add_option("--bandwidth-hz", a->f, "Wanted -3 dB bandwidth, Hz")->required()->check(CLI::PositiveNumber);
  c->add_flag("--json", a->as_json, "Print JSON");
  c->callback([a] {
    const auto p = io::load_profile(a->profile);
    const double C = calib::capacitor_for_bandwidth_F(p, a->f);
    const auto& R = p.filter_R_ohm;
    const double Cmin = R.has_max() ? sensor::rc_capacitor_F(R.max, a->f) : C;
    const double Cmax = R.has_min() ? sensor::rc_capacitor_F(R.min, a->f) : C;
    const bool allowed = p.filter_C_F_range.within(C);
    print_json_or(a->as_json,
                  json{{"profile", p.name}, {"bandwidth_hz", a->f}, {"R_ohm", R.nominal()}, {"C_F", C}, {"C_F_for_R_max", Cmin},
                       {"C_F_for_R_min", Cmax}, {"within_allowed_range", allowed}},
                  fmt::format("{}: C = {:.4g} uF for {:.4g} Hz with R = {:.4g} kohm (R tolerance -> {:.4g}..{:.4g} uF){}\n",
                              p.name, C * 1e6, a->f, R.nominal() * 1e-3, Cmin * 1e6, Cmax * 1e6,
                              allowed ? "" : "  WARNING: outside the data sheet's capacitor range"),
                  "");
  });
}

void cmd_nyquist(CLI::App& parent) {
  struct A {
    std::string profile, testbed;
    double C_uF = 0.0, rate_hz = 0.0;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto* c = parent.add_subcommand("nyquist",
                                  "Report 6.2 aliasing check: sensor bandwidth 1/(2 pi R C) must not exceed fs/2. Exit 1 on a warning");
  c->add_option("--testbed", a->testbed, "Test-bed file (both sensors with their fitted capacitors)");
  c->add_option("--profile", a->profile, "One sensor profile instead of a test bed (needs --C-uF, default: its eval-board C)");
  c->add_option("--C-uF", a->C_uF, "Fitted capacitor, uF (with --profile)")->check(CLI::PositiveNumber);
  c->add_option("--rate-hz", a->rate_hz, "Sampling rate, Hz (default: 1 / the test bed's sample interval)")->check(CLI::PositiveNumber);
  c->add_flag("--json", a->as_json, "Print JSON");
  c->callback([a] {
    std::vector<calib::NyquistCheck> checks;
    if (!a->profile.empty()) {
      const auto p = io::load_profile(a->profile);
      const double C = a->C_uF > 0 ? a->C_uF * 1e-6 : p.default_C_F;
      if (!(C > 0)) throw InputError("<command line>", 0, "--C-uF", "profile has no default capacitor; give --C-uF");
      if (!(a->rate_hz > 0)) throw InputError("<command line>", 0, "--rate-hz", "required with --profile");
      checks.push_back(calib::nyquist_check(p, C, a->rate_hz));
    } else {
      const auto tb = io::load_testbed(a->testbed.empty() ? "testbed-2007" : a->testbed);
      checks = calib::nyquist_check(tb, a->rate_hz > 0 ? a->rate_hz : sensor::kNaN);
    }
    bool warn = false;
    json j = json::array();
    std::string text;
    for (const auto& k : checks) {
      warn = warn || !k.ok;
      j.push_back({{"sensor", k.sensor}, {"C_F", k.capacitor_F}, {"bandwidth_hz", k.bandwidth_hz},
                   {"bandwidth_worst_hz", k.bandwidth_worst_hz}, {"sample_rate_hz", k.sample_rate_hz},
                   {"nyquist_hz", k.nyquist_hz}, {"ok", k.ok}, {"ok_worst_case", k.ok_worst_case},
                   {"gain_at_nyquist", k.gain_at_nyquist}, {"aliased_noise_fraction", k.aliased_noise_fraction},
                   {"message", k.message}});
      text += k.message + "\n";
      if (!k.ok) std::cerr << "memsnav: " << k.message << "\n";
    }
    print_json_or(a->as_json, json{{"checks", j}, {"warning", warn}}, text, "");
    if (warn) memsnav::cli::set_exit_code(memsnav::cli::kExitFailure);
  });
}

const memsnav::cli::Registrar reg{"calibrate", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("calibrate",
                                  "The report's calibration steps (5.2.1, 6.2, 6.7); see docs/calibration-basic.md");
  cmd->require_subcommand(1);
  cmd_bias(*cmd);
  cmd_tumble(*cmd);
  cmd_gyro_rate(*cmd);
  cmd_rnull(*cmd);
  cmd_capacitor(*cmd);
  cmd_nyquist(*cmd);
}};
}  // namespace
