// `memsnav profile list|show`: the sensor profiles and test-bed files (profiles/*.yaml, docs/profiles.md).
#include <fmt/core.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sensor/analog.hpp"

namespace profile_command {
namespace {
using memsnav::sensor::AnalogSensorProfile;
using memsnav::sensor::MinTypMax;
using nlohmann::json;

json mtm_json(const MinTypMax& m, double scale) {
  json j = json::object();
  if (m.has_min()) j["min"] = m.min * scale;
  if (m.has_typ()) j["typ"] = m.typ * scale;
  if (m.has_max()) j["max"] = m.max * scale;
  return j;
}

std::string mtm_text(const MinTypMax& m, double scale, const char* unit) {
  if (!m.has_min() && !m.has_typ() && !m.has_max()) return "-";
  auto f = [&](double v) { return std::isnan(v) ? std::string("-") : fmt::format("{:.6g}", v * scale); };
  return fmt::format("min {} / typ {} / max {} {}", f(m.min), f(m.typ), f(m.max), unit);
}

std::string num_text(double v, double scale, const char* unit) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.6g} {}", v * scale, unit);
}

// Each figure in datasheet units (text) and SI (JSON keys carry the unit).
struct Row {
  std::string label;
  std::string text;
};

void show_sensor(const AnalogSensorProfile& p, bool as_json) {
  const bool acc = p.kind == memsnav::sensor::SensorKind::accelerometer;
  const double m = acc ? memsnav::units::kStandardGravity : memsnav::units::kPi / 180.0;  // SI per g or per deg/s
  const char* mu = acc ? "g" : "deg/s";
  const std::string per = std::string("/") + mu;
  if (as_json) {
    json j;
    j["name"] = p.name;
    j["kind"] = acc ? "accelerometer" : "gyroscope";
    j["description"] = p.description;
    j["datasheet"] = p.datasheet;
    j["file"] = p.source_file;
    j["axes"] = p.axes;
    const char* si = acc ? "mps2" : "radps";
    j["supply_V"] = mtm_json(p.supply_V, 1);
    j["supply_nominal_V"] = p.supply_nominal_V;
    j["ratiometric"] = p.ratiometric;
    j[std::string("range_") + si] = p.range_si;
    j[std::string("sensitivity_V_per_") + si] = mtm_json(p.sensitivity_V_per_si, 1);
    j[std::string("sensitivity_over_temp_V_per_") + si] = mtm_json(p.sensitivity_over_temp_V_per_si, 1);
    j[std::string("sensitivity_per_supply_V_per_V_per_") + si] = mtm_json(p.sensitivity_per_supply_V_per_V_per_si, 1);
    j["sensitivity_tempco_frac"] = mtm_json(p.sensitivity_tempco_frac, 1);
    j["sensitivity_supply_frac_per_V"] = p.sensitivity_supply_frac_per_V;
    j["zero_V"] = mtm_json(p.zero_V, 1);
    j[std::string("zero_deviation_") + si] = mtm_json(p.zero_deviation_si, 1);
    j["zero_tempco_V_per_K"] = mtm_json(p.zero_tempco_V_per_K, 1);
    j["zero_drift_over_temp_V"] = mtm_json(p.zero_drift_over_temp_V, 1);
    j[std::string("null_supply_") + si + "_per_V"] = p.null_supply_si_per_V;
    j["g_sensitivity_radps_per_mps2"] = p.g_sensitivity_si_per_mps2;
    j["nonlinearity_frac_fs"] = mtm_json(p.nonlinearity_frac_fs, 1);
    j["cross_axis_frac"] = mtm_json(p.cross_axis_frac, 1);
    j["alignment_error_rad"] = p.alignment_error_rad;
    j["axis_to_axis_alignment_rad"] = p.axis_to_axis_alignment_rad;
    j[std::string("noise_density_") + si + "_per_sqrt_hz"] = p.noise_density_si_per_sqrt_hz;
    j["output_noise_V_rms"] = mtm_json(p.output_noise_V_rms, 1);
    j["output_noise_bandwidth_hz"] = p.output_noise_bandwidth_hz;
    j["filter_R_ohm"] = mtm_json(p.filter_R_ohm, 1);
    j["filter_C_F_range"] = mtm_json(p.filter_C_F_range, 1);
    j["default_C_F"] = p.default_C_F;
    if (p.default_C_F > 0) j["default_bandwidth_hz"] = p.bandwidth_hz(p.default_C_F);
    j["bandwidth_range_hz"] = mtm_json(p.bandwidth_range_hz, 1);
    j["resonant_frequency_hz"] = p.resonant_frequency_hz;
    json st = json::array();
    for (const auto& s : p.self_tests)
      st.push_back({{"pin", s.pin}, {"response_V", mtm_json(s.response_V, 1)}, {"logic_high_min_V", s.logic_high_min_V},
                    {"logic_low_max_V", s.logic_low_max_V}});
    j["self_tests"] = st;
    if (p.temperature_sensor)
      j["temperature_sensor"] = {{"V_at_ref_V", p.temperature_sensor->V_at_ref},
                                 {"T_ref_K", p.temperature_sensor->T_ref_K},
                                 {"scale_V_per_K", p.temperature_sensor->scale_V_per_K}};
    j["swing_low_V"] = p.swing_low_V;
    j["swing_high_V"] = p.swing_high_V;
    j["swing_high_tracks_supply"] = p.swing_high_tracks_supply;
    j["reference_V"] = mtm_json(p.reference_V, 1);
    j["supply_current_A"] = mtm_json(p.supply_current_A, 1);
    j["turn_on_time_s"] = p.turn_on_time_s;
    j["temp_min_K"] = p.temp_min_K;
    j["temp_max_K"] = p.temp_max_K;
    json prov = json::object();
    for (const auto& [k, v] : p.provenance) prov[k] = v;
    j["provenance"] = prov;
    // NaN is not JSON: dump turns it into null, which means "not given by the data sheet".
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::vector<Row> rows;
  auto add = [&](const std::string& l, const std::string& t) { rows.push_back({l, t}); };
  add("name", p.name);
  add("kind", acc ? "accelerometer" : "gyroscope");
  add("description", p.description);
  add("datasheet", p.datasheet);
  add("file", p.source_file);
  std::string axes;
  for (const auto& a : p.axes) axes += (axes.empty() ? "" : ",") + a;
  add("axes", axes);
  add("supply", mtm_text(p.supply_V, 1, "V") + fmt::format(" (figures at {:.3g} V)", p.supply_nominal_V));
  add("ratiometric", p.ratiometric ? "yes (zero and sensitivity scale with Vs)" : "no");
  add("range", "+-" + num_text(p.range_si, 1 / m, mu));
  add("sensitivity", mtm_text(p.sensitivity_V_per_si, 1e3 * m, ("mV" + per).c_str()));
  add("sensitivity over temperature", mtm_text(p.sensitivity_over_temp_V_per_si, 1e3 * m, ("mV" + per).c_str()));
  add("sensitivity per supply volt", mtm_text(p.sensitivity_per_supply_V_per_V_per_si, 1e3 * m, ("mV/V" + per).c_str()));
  add("sensitivity tempco", mtm_text(p.sensitivity_tempco_frac, 100, "%"));
  add("sensitivity supply sensitivity", num_text(p.sensitivity_supply_frac_per_V, 100, "%/V"));
  add("zero / null", mtm_text(p.zero_V, 1, "V"));
  add("zero deviation", mtm_text(p.zero_deviation_si, acc ? 1e3 / m : 1 / m, acc ? "mg" : "deg/s"));
  add("zero tempco", mtm_text(p.zero_tempco_V_per_K, 1e3, "mV/K"));
  add("zero drift over temperature", mtm_text(p.zero_drift_over_temp_V, 1e3, "mV"));
  add("null supply sensitivity", num_text(p.null_supply_si_per_V, 1 / m, (std::string(mu) + "/V").c_str()));
  add("linear acceleration effect",
      num_text(p.g_sensitivity_si_per_mps2, memsnav::units::kStandardGravity * 180.0 / memsnav::units::kPi, "deg/s/g"));
  add("nonlinearity", mtm_text(p.nonlinearity_frac_fs, 100, "% FS"));
  add("cross-axis sensitivity", mtm_text(p.cross_axis_frac, 100, "%"));
  add("package alignment", num_text(p.alignment_error_rad, 180 / memsnav::units::kPi, "deg"));
  add("axis-to-axis alignment", num_text(p.axis_to_axis_alignment_rad, 180 / memsnav::units::kPi, "deg"));
  add("noise density", acc ? num_text(p.noise_density_si_per_sqrt_hz, 1e6 / m, "ug/sqrt(Hz)")
                           : num_text(p.noise_density_si_per_sqrt_hz, 1 / m, "deg/s/sqrt(Hz)"));
  add("output noise", mtm_text(p.output_noise_V_rms, 1e3, "mV rms") +
                          (std::isnan(p.output_noise_bandwidth_hz) ? "" : fmt::format(" (< {:.6g} Hz)", p.output_noise_bandwidth_hz)));
  add("filter R", mtm_text(p.filter_R_ohm, 1e-3, "kohm"));
  add("filter C range", mtm_text(p.filter_C_F_range, 1e6, "uF"));
  add("default C", num_text(p.default_C_F, 1e6, "uF") +
                       (p.default_C_F > 0 ? fmt::format(" -> {:.4g} Hz", p.bandwidth_hz(p.default_C_F)) : ""));
  add("bandwidth range", mtm_text(p.bandwidth_range_hz, 1, "Hz"));
  add("resonant frequency", num_text(p.resonant_frequency_hz, 1e-3, "kHz"));
  for (const auto& s : p.self_tests)
    add("self test " + s.pin, mtm_text(s.response_V, 1e3, "mV") +
                                  fmt::format(" (logic 1 >= {}, logic 0 <= {})", num_text(s.logic_high_min_V, 1, "V"),
                                              num_text(s.logic_low_max_V, 1, "V")));
  if (p.temperature_sensor)
    add("temperature sensor", fmt::format("{:.4g} V at {:.5g} K, {:.4g} mV/K", p.temperature_sensor->V_at_ref,
                                          p.temperature_sensor->T_ref_K, p.temperature_sensor->scale_V_per_K * 1e3));
  add("output swing", fmt::format("{} .. {}{}", num_text(p.swing_low_V, 1, "V"), num_text(p.swing_high_V, 1, "V"),
                                  p.swing_high_tracks_supply ? " (high = Vs - const)" : ""));
  add("reference output", mtm_text(p.reference_V, 1, "V"));
  add("supply current", mtm_text(p.supply_current_A, 1e3, "mA"));
  add("turn-on time", num_text(p.turn_on_time_s, 1e3, "ms"));
  add("temperature range", fmt::format("{} .. {}", num_text(p.temp_min_K - 273.15, 1, "degC"), num_text(p.temp_max_K - 273.15, 1, "degC")));
  for (const auto& [k, v] : p.provenance) add("source of " + k, v);
  for (const auto& r : rows) fmt::print("{:<32} {}\n", r.label, r.text);
}

void show_testbed(const memsnav::sensor::TestBedConfig& tb, bool as_json) {
  const double fs = 1.0 / tb.sample_interval_s;
  const double bw_a = tb.accelerometer.bandwidth_hz(tb.accel_C_F);
  const double bw_g = tb.gyroscope.bandwidth_hz(tb.gyro_C_F);
  if (as_json) {
    json j{{"name", tb.name},
           {"kind", "testbed"},
           {"description", tb.description},
           {"file", tb.source_file},
           {"accelerometer", tb.accelerometer_profile},
           {"gyroscope", tb.gyroscope_profile},
           {"accel_C_F", tb.accel_C_F},
           {"gyro_C_F", tb.gyro_C_F},
           {"accel_bandwidth_hz", bw_a},
           {"gyro_bandwidth_hz", bw_g},
           {"supply_V", tb.supply_V},
           {"adc_bits", tb.adc.bits},
           {"adc_vref_V", tb.adc.vref_V},
           {"adc_V_per_count", tb.adc.volts_per_count()},
           {"sample_interval_s", tb.sample_interval_s},
           {"sample_interval_max_s", tb.sample_interval_max_s},
           {"sample_rate_hz", fs},
           {"calibration_points", tb.calibration_points},
           {"channels", tb.channels}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  fmt::print("{:<32} {}\n{:<32} {}\n{:<32} {}\n", "name", tb.name, "description", tb.description, "file", tb.source_file);
  fmt::print("{:<32} {} (C = {:.4g} uF -> {:.4g} Hz)\n", "accelerometer", tb.accelerometer_profile, tb.accel_C_F * 1e6, bw_a);
  fmt::print("{:<32} {} (C = {:.4g} uF -> {:.4g} Hz)\n", "gyroscope", tb.gyroscope_profile, tb.gyro_C_F * 1e6, bw_g);
  fmt::print("{:<32} {:.4g} V\n", "supply", tb.supply_V);
  fmt::print("{:<32} {} bits, vref {:.4g} V, {:.7g} V/count\n", "ADC", tb.adc.bits, tb.adc.vref_V, tb.adc.volts_per_count());
  fmt::print("{:<32} {:.4g} s ({:.4g} Hz, fs/2 = {:.4g} Hz){}\n", "sample interval", tb.sample_interval_s, fs, fs / 2,
             std::isnan(tb.sample_interval_max_s) ? "" : fmt::format(", worst {:.4g} s", tb.sample_interval_max_s));
  fmt::print("{:<32} {} samples per channel\n", "calibration points", tb.calibration_points);
  std::string ch;
  for (const auto& c : tb.channels) ch += (ch.empty() ? "" : ", ") + c;
  fmt::print("{:<32} {}\n", "channels", ch);
}

const memsnav::cli::Registrar reg{"profile", [](CLI::App& root) {
  auto* cmd = root.add_subcommand("profile",
                                  "Sensor profiles and test-bed files (profiles/*.yaml; folder from $MEMSNAV_PROFILE_DIR "
                                  "or <source>/profiles). See docs/profiles.md.");
  cmd->require_subcommand(1);
  auto* list = cmd->add_subcommand("list", "List bundled profiles: name, type, description");
  auto list_json = std::make_shared<bool>(false);
  list->add_flag("--json", *list_json,
                 "Print one JSON array of {name, type, description}; a broken file is listed with its error");
  list->callback([list_json] {
    bool bad = false;
    json all = json::array();
    for (const auto& n : memsnav::io::list_profiles()) {
      // One broken file must not hide the others: report it and fail at the end.
      try {
        const std::string t = memsnav::io::profile_type(n);
        std::string desc;
        if (t == "testbed") desc = memsnav::io::load_testbed(n).description;
        else desc = memsnav::io::load_profile(n).description;
        if (*list_json) all.push_back({{"name", n}, {"type", t}, {"description", desc}});
        else fmt::print("{:<24} {:<14} {}\n", n, t, desc);
      } catch (const memsnav::InputError& e) {
        std::cerr << "memsnav: error: " << e.what() << "\n";
        if (*list_json) all.push_back({{"name", n}, {"type", nullptr}, {"error", e.what()}});
        bad = true;
      }
    }
    if (*list_json) std::cout << all.dump(2) << "\n";
    if (bad) memsnav::cli::set_exit_code(memsnav::cli::kExitBadInput);
  });
  auto name = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  auto* show = cmd->add_subcommand("show", "Print every figure of a profile with its unit (datasheet units; --json: SI)");
  show->add_option("NAME", *name, "Profile name (e.g. adxl203, testbed-2007) or path to a .yaml file")->required();
  show->add_flag("--json", *as_json, "Print one JSON object with SI values, unit-suffixed keys (null = not given)");
  show->callback([name, as_json] {
    if (memsnav::io::profile_type(*name) == "testbed") show_testbed(memsnav::io::load_testbed(*name), *as_json);
    else show_sensor(memsnav::io::load_profile(*name), *as_json);
  });
}};
}  // namespace
}  // namespace profile_command
