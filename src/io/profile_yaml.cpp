// YAML profile loader: datasheet units in the file, SI in the structs (see docs/profiles.md).
#include "memsnav/io/profile_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/data_dir.hpp"
#include "memsnav/io/parse.hpp"
#include "yaml_util.hpp"

namespace memsnav::io {
namespace fs = std::filesystem;
using sensor::AnalogSensorProfile;
using sensor::MinTypMax;
using sensor::SensorKind;

namespace {

struct ProfileCtx {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    throw InputError(file, line_of(n), key, msg);
  }
};

YAML::Node parse_text(const std::string& text, const std::string& file) {
  check_utf8(text, file);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0, "",
                     "YAML syntax error: " + e.msg);
  }
}

double number(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) c.fail(n, key, "expected a number");
  return parse_double(n.Scalar(), c.file, line_of(n), key);
}

double positive(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  const double v = number(c, n, key);
  if (!(v > 0.0)) c.fail(n, key, "must be > 0 (got " + n.Scalar() + ")");
  return v;
}

long long integer(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) c.fail(n, key, "expected an integer");
  return parse_integer(n.Scalar(), c.file, line_of(n), key);
}

std::string text(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) c.fail(n, key, "expected a string");
  return n.Scalar();
}

bool boolean(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) c.fail(n, key, "expected true or false");
  const std::string& s = n.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  c.fail(n, key, "expected true or false (got '" + s + "')");
}

std::vector<std::string> string_list(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) c.fail(n, key, "expected a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(text(c, n[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

void require_map(const ProfileCtx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsMap()) c.fail(n, key, "expected a mapping");
}

/// Iterate a mapping's entries, rejecting duplicate keys.
void for_each_entry(const ProfileCtx& c, const YAML::Node& map, const std::string& prefix,
                    const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& f) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string k = it->first.Scalar();
    const std::string path = prefix.empty() ? k : prefix + "." + k;
    if (!seen.insert(k).second) c.fail(it->first, path, "duplicate key");
    f(k, it->second, path);
  }
}

enum class Sign { any, positive, nonnegative };

/// A datasheet figure: a number (the typical value) or {min, typ, max} or {typ_abs, max_abs} for "+-"
/// figures (signed limits -max_abs..+max_abs, typical magnitude typ_abs). Scaled by `factor` to SI.
MinTypMax figure(const ProfileCtx& c, const YAML::Node& n, const std::string& key, double factor, Sign sign = Sign::any) {
  MinTypMax m;
  auto check_sign = [&](const YAML::Node& v, const std::string& k, double x) {
    if (sign == Sign::positive && !(x > 0.0)) c.fail(v, k, "must be > 0");
    if (sign == Sign::nonnegative && !(x >= 0.0)) c.fail(v, k, "must be >= 0");
  };
  if (n.IsScalar()) {
    m.typ = number(c, n, key);
    check_sign(n, key, m.typ);
    m.typ *= factor;
    return m;
  }
  if (!n.IsMap()) c.fail(n, key, "expected a number or a mapping {min, typ, max}");
  bool plain = false, pm = false;
  for_each_entry(c, n, key, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    const double x = number(c, v, path);
    if (k == "min" || k == "typ" || k == "max") {
      plain = true;
      check_sign(v, path, x);
      (k == "min" ? m.min : k == "typ" ? m.typ : m.max) = x * factor;
    } else if (k == "typ_abs" || k == "max_abs") {
      pm = true;
      if (!(x >= 0.0)) c.fail(v, path, "a +- magnitude must be >= 0");
      if (k == "typ_abs") {
        m.typ = x * factor;
      } else {
        m.min = -x * factor;
        m.max = x * factor;
      }
    } else {
      c.fail(v, path, "unknown key (allowed: min, typ, max, typ_abs, max_abs)");
    }
  });
  if (plain && pm) c.fail(n, key, "mix of min/typ/max and typ_abs/max_abs");
  if (!m.has_min() && !m.has_typ() && !m.has_max()) c.fail(n, key, "empty figure");
  if (m.has_min() && m.has_max() && m.min > m.max) c.fail(n, key, "min > max");
  if (plain && m.has_typ() && !m.within(m.typ)) c.fail(n, key, "typ outside [min, max]");
  return m;
}

constexpr double kG = units::kStandardGravity;
constexpr double kDeg = units::kPi / 180.0;

std::string kind_name(SensorKind k) { return k == SensorKind::accelerometer ? "accelerometer" : "gyroscope"; }

// Measurand-dependent keys: which kind they belong to.
const std::set<std::string> kAccelOnly{"range_g", "sensitivity_mV_per_g", "sensitivity_per_supply_mV_per_V_per_g",
                                       "zero_deviation_mg", "zero_tempco_mg_per_degC",
                                       "noise_density_ug_per_sqrt_hz"};
const std::set<std::string> kGyroOnly{"range_dps", "sensitivity_mV_per_dps", "sensitivity_over_temp_mV_per_dps",
                                      "zero_deviation_dps", "zero_tempco_dps_per_degC", "null_supply_dps_per_V",
                                      "g_sensitivity_dps_per_g", "rate_noise_density_dps_per_sqrt_hz"};

sensor::SelfTest self_test(const ProfileCtx& c, const YAML::Node& n, const std::string& path) {
  require_map(c, n, path);
  sensor::SelfTest st;
  bool has_pin = false, has_resp = false;
  for_each_entry(c, n, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
    if (k == "pin") {
      st.pin = text(c, v, p);
      has_pin = true;
    } else if (k == "response_mV") {
      st.response_V = figure(c, v, p, 1e-3);
      has_resp = true;
    } else if (k == "response_V") {
      st.response_V = figure(c, v, p, 1.0);
      has_resp = true;
    } else if (k == "logic_high_min_V") {
      st.logic_high_min_V = positive(c, v, p);
    } else if (k == "logic_low_max_V") {
      st.logic_low_max_V = number(c, v, p);
    } else {
      c.fail(v, p, "unknown key (allowed: pin, response_mV, response_V, logic_high_min_V, logic_low_max_V)");
    }
  });
  if (!has_pin) c.fail(n, path + ".pin", "missing required key");
  if (!has_resp) c.fail(n, path + ".response_mV", "missing required key");
  return st;
}

sensor::TemperatureSensor temp_sensor(const ProfileCtx& c, const YAML::Node& n, const std::string& path) {
  require_map(c, n, path);
  sensor::TemperatureSensor ts;
  std::set<std::string> got;
  for_each_entry(c, n, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
    if (k == "V_at_ref_V") ts.V_at_ref = positive(c, v, p);
    else if (k == "T_ref_K") ts.T_ref_K = positive(c, v, p);
    else if (k == "T_ref_degC") ts.T_ref_K = units::degC_to_K(number(c, v, p));
    else if (k == "scale_mV_per_K") ts.scale_V_per_K = positive(c, v, p) * 1e-3;
    else if (k == "scale_V_per_K") ts.scale_V_per_K = positive(c, v, p);
    else c.fail(v, p, "unknown key (allowed: V_at_ref_V, T_ref_K, T_ref_degC, scale_mV_per_K, scale_V_per_K)");
    got.insert(k.substr(0, 5));
  });
  for (const char* req : {"V_at_", "T_ref", "scale"})
    if (!got.count(req)) c.fail(n, path, std::string("missing required key starting '") + req + "'");
  if (!(ts.T_ref_K > 0.0)) c.fail(n, path + ".T_ref", "reference temperature must be above 0 K");
  return ts;
}

// What the entries of one profile leave for the checks after them.
struct ProfileEntries {
  std::set<std::string> keys;
  MinTypMax zero_tempco_meas;  // zero tempco in measurand units: converted once the sensitivity is known
  bool zero_tempco_in_meas = false;
  std::optional<YAML::Node> provenance;
};

// Identity, supply, range and sensitivity keys of a profile; false when k is none of them.
bool identity_or_sensitivity_key(AnalogSensorProfile& p, const ProfileCtx& c, const std::string& k, const YAML::Node& v,
                                 const std::string& path) {
  // Per-measurand factors: g -> m/s^2, deg/s -> rad/s.
  const double meas = p.kind == SensorKind::accelerometer ? kG : kDeg;
  if (k == "format_version") {
    if (integer(c, v, path) != 1) c.fail(v, path, "unsupported format_version (this build reads 1)");
  } else if (k == "type") {
  } else if (k == "name") {
    p.name = text(c, v, path);
    if (p.name.empty()) c.fail(v, path, "must not be empty");
  } else if (k == "description") {
    p.description = text(c, v, path);
  } else if (k == "datasheet") {
    p.datasheet = text(c, v, path);
    if (p.datasheet.empty()) c.fail(v, path, "must cite the data sheet");
  } else if (k == "axes") {
    p.axes = string_list(c, v, path);
    if (p.axes.empty()) c.fail(v, path, "at least one axis");
    for (const auto& a : p.axes)
      if (a != "x" && a != "y" && a != "z") c.fail(v, path, "axis must be x, y or z (got '" + a + "')");
  } else if (k == "supply_V") {
    p.supply_V = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "supply_nominal_V") {
    p.supply_nominal_V = positive(c, v, path);
  } else if (k == "ratiometric") {
    p.ratiometric = boolean(c, v, path);
  } else if (k == "range_g" || k == "range_dps") {
    p.range_si = positive(c, v, path) * meas;
  } else if (k == "sensitivity_mV_per_g" || k == "sensitivity_mV_per_dps") {
    p.sensitivity_V_per_si = figure(c, v, path, 1e-3 / meas, Sign::positive);
  } else if (k == "sensitivity_over_temp_mV_per_dps") {
    p.sensitivity_over_temp_V_per_si = figure(c, v, path, 1e-3 / meas, Sign::positive);
  } else if (k == "sensitivity_per_supply_mV_per_V_per_g") {
    p.sensitivity_per_supply_V_per_V_per_si = figure(c, v, path, 1e-3 / meas, Sign::positive);
  } else if (k == "sensitivity_tempco_pct") {
    p.sensitivity_tempco_frac = figure(c, v, path, 1e-2);
  } else if (k == "sensitivity_supply_pct_per_V") {
    p.sensitivity_supply_frac_per_V = number(c, v, path) * 1e-2;
  } else {
    return false;
  }
  return true;
}

// Zero, tempco, noise, filter, swing and the remaining keys; an unknown key is an error.
void zero_filter_or_other_key(AnalogSensorProfile& p, ProfileEntries& e, const ProfileCtx& c, const std::string& k,
                              const YAML::Node& v, const std::string& path) {
  if (k == "zero_V") {
    p.zero_V = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "zero_deviation_mg") {
    p.zero_deviation_si = figure(c, v, path, 1e-3 * kG);
  } else if (k == "zero_deviation_dps") {
    p.zero_deviation_si = figure(c, v, path, kDeg);
  } else if (k == "zero_tempco_mg_per_degC") {
    e.zero_tempco_meas = figure(c, v, path, 1e-3 * kG);
    e.zero_tempco_in_meas = true;
  } else if (k == "zero_tempco_dps_per_degC") {
    e.zero_tempco_meas = figure(c, v, path, kDeg);
    e.zero_tempco_in_meas = true;
  } else if (k == "zero_tempco_mV_per_degC") {
    p.zero_tempco_V_per_K = figure(c, v, path, 1e-3);
  } else if (k == "zero_drift_over_temp_mV") {
    p.zero_drift_over_temp_V = figure(c, v, path, 1e-3);
  } else if (k == "null_supply_dps_per_V") {
    p.null_supply_si_per_V = number(c, v, path) * kDeg;
  } else if (k == "g_sensitivity_dps_per_g") {
    const double x = number(c, v, path);
    if (x < 0.0) c.fail(v, path, "must be >= 0");
    p.g_sensitivity_si_per_mps2 = x * kDeg / kG;
  } else if (k == "nonlinearity_pct_fs") {
    p.nonlinearity_frac_fs = figure(c, v, path, 1e-2, Sign::nonnegative);
  } else if (k == "cross_axis_pct") {
    p.cross_axis_frac = figure(c, v, path, 1e-2, Sign::nonnegative);
  } else if (k == "package_alignment_deg") {
    p.alignment_error_rad = number(c, v, path) * kDeg;
    if (p.alignment_error_rad < 0.0) c.fail(v, path, "must be >= 0");
  } else if (k == "axis_to_axis_alignment_deg") {
    p.axis_to_axis_alignment_rad = number(c, v, path) * kDeg;
    if (p.axis_to_axis_alignment_rad < 0.0) c.fail(v, path, "must be >= 0");
  } else if (k == "noise_density_ug_per_sqrt_hz") {
    p.noise_density_si_per_sqrt_hz = positive(c, v, path) * 1e-6 * kG;
  } else if (k == "rate_noise_density_dps_per_sqrt_hz") {
    p.noise_density_si_per_sqrt_hz = positive(c, v, path) * kDeg;
  } else if (k == "output_noise_mV_rms") {
    p.output_noise_V_rms = figure(c, v, path, 1e-3, Sign::positive);
  } else if (k == "output_noise_bandwidth_hz") {
    p.output_noise_bandwidth_hz = positive(c, v, path);
  } else if (k == "filter_R_kohm") {
    p.filter_R_ohm = figure(c, v, path, 1e3, Sign::positive);
  } else if (k == "filter_R_ohm") {
    p.filter_R_ohm = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "filter_C_uF") {
    p.filter_C_F_range = figure(c, v, path, 1e-6, Sign::positive);
  } else if (k == "default_C_uF") {
    p.default_C_F = positive(c, v, path) * 1e-6;
  } else if (k == "default_C_nF") {
    p.default_C_F = positive(c, v, path) * 1e-9;
  } else if (k == "bandwidth_hz") {
    p.bandwidth_range_hz = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "resonant_frequency_khz") {
    p.resonant_frequency_hz = positive(c, v, path) * 1e3;
  } else if (k == "self_tests") {
    if (!v.IsSequence()) c.fail(v, path, "expected a list of {pin, response_mV}");
    for (std::size_t i = 0; i < v.size(); ++i) p.self_tests.push_back(self_test(c, v[i], path + "[" + std::to_string(i) + "]"));
  } else if (k == "temperature_sensor") {
    p.temperature_sensor = temp_sensor(c, v, path);
  } else if (k == "output_swing_low_V") {
    p.swing_low_range_V = figure(c, v, path, 1.0, Sign::nonnegative);
  } else if (k == "output_swing_high_V") {
    p.swing_high_range_V = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "output_swing_high_tracks_supply") {
    p.swing_high_tracks_supply = boolean(c, v, path);
  } else if (k == "reference_V") {
    p.reference_V = figure(c, v, path, 1.0, Sign::positive);
  } else if (k == "supply_current_mA") {
    p.supply_current_A = figure(c, v, path, 1e-3, Sign::positive);
  } else if (k == "turn_on_time_ms") {
    p.turn_on_time_s = positive(c, v, path) * 1e-3;
  } else if (k == "temperature_range_degC") {
    const MinTypMax r = figure(c, v, path, 1.0);
    if (!r.has_min() || !r.has_max()) c.fail(v, path, "needs min and max");
    p.temp_min_K = units::degC_to_K(r.min);
    p.temp_max_K = units::degC_to_K(r.max);
    if (!(p.temp_min_K > 0.0)) c.fail(v, path, "below absolute zero");
  } else if (k == "provenance") {
    require_map(c, v, path);
    e.provenance = v;
  } else {
    c.fail(v, path, "unknown key (see docs/profiles.md for the keys of a " + kind_name(p.kind) + " profile)");
  }
}

AnalogSensorProfile parse_profile_node(const YAML::Node& root, const ProfileCtx& c) {
  if (!root.IsMap()) c.fail(root, "", "a profile must be a YAML mapping");
  AnalogSensorProfile p;
  p.source_file = c.file;
  const YAML::Node type = root["type"];
  if (!type) c.fail(root, "type", "missing required key (accelerometer or gyroscope)");
  const std::string t = text(c, type, "type");
  if (t == "accelerometer") p.kind = SensorKind::accelerometer;
  else if (t == "gyroscope") p.kind = SensorKind::gyroscope;
  else if (t == "testbed") c.fail(type, "type", "this is a test-bed file; load it with load_testbed / --testbed");
  else c.fail(type, "type", "expected accelerometer or gyroscope (got '" + t + "')");
  const bool accel = p.kind == SensorKind::accelerometer;
  ProfileEntries e;
  for_each_entry(c, root, "", [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    e.keys.insert(k);
    if (accel && kGyroOnly.count(k)) c.fail(v, path, "key is for gyroscope profiles; this profile is type accelerometer");
    if (!accel && kAccelOnly.count(k)) c.fail(v, path, "key is for accelerometer profiles; this profile is type gyroscope");
    if (!identity_or_sensitivity_key(p, c, k, v, path)) zero_filter_or_other_key(p, e, c, k, v, path);
  });

  const auto require = [&](std::initializer_list<const char*> alternatives) {
    for (const char* a : alternatives)
      if (e.keys.count(a)) return;
    c.fail(root, *alternatives.begin(), "missing required key");
  };
  require({"name"});
  require({"datasheet"});
  require({"axes"});
  require(accel ? std::initializer_list<const char*>{"range_g"} : std::initializer_list<const char*>{"range_dps"});
  require(accel ? std::initializer_list<const char*>{"sensitivity_mV_per_g"}
                : std::initializer_list<const char*>{"sensitivity_mV_per_dps"});
  require({"zero_V"});
  require({"filter_R_kohm", "filter_R_ohm"});
  if (!p.sensitivity_V_per_si.has_typ() && !(p.sensitivity_V_per_si.has_min() && p.sensitivity_V_per_si.has_max()))
    c.fail(root["sensitivity_mV_per_" + std::string(accel ? "g" : "dps")], "sensitivity",
           "needs typ, or min and max (no nominal value)");
  if (std::isnan(p.zero_V.nominal())) c.fail(root["zero_V"], "zero_V", "needs typ, or min and max");
  if (std::isnan(p.filter_R_ohm.nominal())) c.fail(root, "filter_R", "needs typ, or min and max");

  if (e.zero_tempco_in_meas) {
    // Measurand per kelvin -> volts per kelvin through the typical sensitivity.
    const double s = p.sensitivity_V_per_si.nominal();
    p.zero_tempco_V_per_K = MinTypMax{e.zero_tempco_meas.min * s, e.zero_tempco_meas.typ * s, e.zero_tempco_meas.max * s};
  }
  // Saturation thresholds: the guaranteed swing (worst case) when tabulated, else typical.
  const MinTypMax& lo = p.swing_low_range_V;
  p.swing_low_V = lo.has_max() ? lo.max : lo.has_typ() ? lo.typ : lo.min;
  const MinTypMax& hi = p.swing_high_range_V;
  p.swing_high_V = hi.has_min() ? hi.min : hi.has_typ() ? hi.typ : hi.max;
  if (!std::isnan(p.swing_low_V) && !std::isnan(p.swing_high_V) && p.swing_low_V >= p.swing_high_V)
    c.fail(root["output_swing_low_V"], "output_swing_low_V", "swing low must be below swing high");
  if (p.supply_V.has_min() && p.supply_V.has_max() && !p.supply_V.within(p.supply_nominal_V))
    c.fail(root["supply_nominal_V"], "supply_nominal_V", "outside the operating supply range");
  if (!std::isnan(p.range_si) && !std::isnan(p.swing_high_V)) {
    // The range must fit in the output swing at typical sensitivity (datasheet footnote: range includes swing).
    const double top = p.zero_V.nominal() + p.sensitivity_V_per_si.nominal() * p.range_si;
    if (top > p.swing_high_V + 1e-9 && !p.swing_high_tracks_supply)
      c.fail(root, "range", "range x sensitivity exceeds the output swing");
  }
  if (p.filter_C_F_range.has_min() && p.filter_C_F_range.has_max() && !std::isnan(p.default_C_F) &&
      !p.filter_C_F_range.within(p.default_C_F))
    c.fail(root, "default_C", "outside the allowed capacitor range filter_C");
  if (e.provenance) {
    for_each_entry(c, *e.provenance, "provenance", [&](const std::string& k, const YAML::Node& v, const std::string& path) {
      if (!e.keys.count(k) || k == "provenance") c.fail(v, path, "names a key that is not in this profile");
      p.provenance.emplace_back(k, text(c, v, path));
    });
  }
  return p;
}

bool looks_like_path(const std::string& s) {
  if (s.find('/') != std::string::npos) return true;
  const auto ends = [&](const char* e) {
    const std::string x(e);
    return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
  };
  return ends(".yaml") || ends(".yml");
}

}  // namespace

fs::path profile_dir() {
  if (const char* env = std::getenv("MEMSNAV_PROFILE_DIR"); env != nullptr && *env != '\0') return fs::path(env);
  return data_path("profiles");
}

std::vector<std::string> list_profiles() {
  std::vector<std::string> out;
  const fs::path dir = profile_dir();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

fs::path resolve_profile_path(const std::string& path_or_name) {
  if (path_or_name.empty()) throw InputError("<profile>", 0, "", "empty profile name");
  std::error_code ec;
  if (looks_like_path(path_or_name) || fs::is_regular_file(path_or_name, ec)) {
    if (!fs::is_regular_file(path_or_name, ec)) throw InputError(path_or_name, 0, "", "profile file not found");
    return fs::path(path_or_name);
  }
  const fs::path p = profile_dir() / (path_or_name + ".yaml");
  if (!fs::is_regular_file(p, ec)) {
    std::string avail;
    for (const auto& n : list_profiles()) avail += (avail.empty() ? "" : ", ") + n;
    throw InputError(p.string(), 0, "", "no profile named '" + path_or_name + "' (available: " + avail + ")");
  }
  return p;
}

AnalogSensorProfile parse_profile(const std::string& yaml_text, const std::string& source_name) {
  const ProfileCtx c{source_name};
  return parse_profile_node(parse_text(yaml_text, source_name), c);
}

AnalogSensorProfile load_profile(const std::string& path_or_name) {
  const fs::path p = resolve_profile_path(path_or_name);
  return parse_profile(read_text_file(p), p.string());
}

std::string profile_type(const std::string& path_or_name) {
  const fs::path p = resolve_profile_path(path_or_name);
  const ProfileCtx c{p.string()};
  const YAML::Node root = parse_text(read_text_file(p), c.file);
  if (!root.IsMap() || !root["type"]) c.fail(root, "type", "missing required key");
  return text(c, root["type"], "type");
}

sensor::TestBedConfig load_testbed(const std::string& path_or_name) {
  const fs::path file = resolve_profile_path(path_or_name);
  const ProfileCtx c{file.string()};
  const YAML::Node root = parse_text(read_text_file(file), c.file);
  if (!root.IsMap()) c.fail(root, "", "a test-bed file must be a YAML mapping");
  if (!root["type"]) c.fail(root, "type", "missing required key (testbed)");
  if (text(c, root["type"], "type") != "testbed")
    c.fail(root["type"], "type", "expected 'testbed' (sensor profiles are loaded with load_profile / --profile)");
  sensor::TestBedConfig tb;
  tb.source_file = c.file;
  std::set<std::string> keys;
  YAML::Node accel_node, gyro_node;
  // A sensor named by the test bed: a file next to it first, else the profile folder.
  const auto load_sensor = [&](const YAML::Node& v, const std::string& path) {
    const std::string name = text(c, v, path);
    const fs::path local = file.parent_path() / (name + ".yaml");
    std::error_code ec;
    try {
      return (!looks_like_path(name) && fs::is_regular_file(local, ec)) ? load_profile(local.string()) : load_profile(name);
    } catch (const InputError& e) {
      if (e.line() == 0 && e.field().empty())  // not found: point at the referencing key
        throw InputError(c.file, line_of(v), path, e.what());
      throw;
    }
  };
  for_each_entry(c, root, "", [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    keys.insert(k);
    if (k == "format_version") {
      if (integer(c, v, path) != 1) c.fail(v, path, "unsupported format_version (this build reads 1)");
    } else if (k == "type") {
    } else if (k == "name") {
      tb.name = text(c, v, path);
    } else if (k == "description") {
      tb.description = text(c, v, path);
    } else if (k == "source") {
      (void)text(c, v, path);
    } else if (k == "accelerometer") {
      tb.accelerometer = load_sensor(v, path);
      tb.accelerometer_profile = v.Scalar();
      accel_node = v;
      if (tb.accelerometer.kind != SensorKind::accelerometer) c.fail(v, path, "profile is not an accelerometer");
    } else if (k == "gyroscope") {
      tb.gyroscope = load_sensor(v, path);
      tb.gyroscope_profile = v.Scalar();
      gyro_node = v;
      if (tb.gyroscope.kind != SensorKind::gyroscope) c.fail(v, path, "profile is not a gyroscope");
    } else if (k == "accel_C_uF") {
      tb.accel_C_F = positive(c, v, path) * 1e-6;
    } else if (k == "accel_C_nF") {
      tb.accel_C_F = positive(c, v, path) * 1e-9;
    } else if (k == "gyro_C_uF") {
      tb.gyro_C_F = positive(c, v, path) * 1e-6;
    } else if (k == "gyro_C_nF") {
      tb.gyro_C_F = positive(c, v, path) * 1e-9;
    } else if (k == "supply_V") {
      tb.supply_V = positive(c, v, path);
    } else if (k == "adc") {
      require_map(c, v, path);
      bool bits = false, vref = false;
      for_each_entry(c, v, path, [&](const std::string& ak, const YAML::Node& av, const std::string& ap) {
        if (ak == "bits") {
          const long long b = integer(c, av, ap);
          if (b < 1 || b > 24) c.fail(av, ap, "ADC bits must be 1..24");
          tb.adc.bits = static_cast<int>(b);
          bits = true;
        } else if (ak == "vref_V") {
          tb.adc.vref_V = positive(c, av, ap);
          vref = true;
        } else {
          c.fail(av, ap, "unknown key (allowed: bits, vref_V)");
        }
      });
      if (!bits) c.fail(v, path + ".bits", "missing required key");
      if (!vref) c.fail(v, path + ".vref_V", "missing required key");
    } else if (k == "sample_interval_s") {
      tb.sample_interval_s = positive(c, v, path);
    } else if (k == "sample_interval_max_s") {
      tb.sample_interval_max_s = positive(c, v, path);
    } else if (k == "calibration_points") {
      const long long n = integer(c, v, path);
      if (n < 1 || n > 100000000) c.fail(v, path, "must be >= 1");
      tb.calibration_points = static_cast<int>(n);
    } else if (k == "channels") {
      tb.channels = string_list(c, v, path);
    } else {
      c.fail(v, path, "unknown key (see docs/profiles.md for test-bed keys)");
    }
  });
  for (const char* req : {"name", "accelerometer", "gyroscope", "adc", "sample_interval_s"})
    if (!keys.count(req)) c.fail(root, req, "missing required key");
  if (!keys.count("accel_C_uF") && !keys.count("accel_C_nF")) c.fail(root, "accel_C_uF", "missing required key");
  if (!keys.count("gyro_C_uF") && !keys.count("gyro_C_nF")) c.fail(root, "gyro_C_uF", "missing required key");
  const auto check_C = [&](const sensor::AnalogSensorProfile& s, double C, const YAML::Node& n, const char* key) {
    if (s.filter_C_F_range.has_min() && s.filter_C_F_range.has_max() && !s.filter_C_F_range.within(C))
      c.fail(n, key, "capacitor outside the " + s.name + " allowed range");
  };
  check_C(tb.accelerometer, tb.accel_C_F, accel_node, "accel_C");
  check_C(tb.gyroscope, tb.gyro_C_F, gyro_node, "gyro_C");
  if (!std::isnan(tb.sample_interval_max_s) && tb.sample_interval_max_s < tb.sample_interval_s)
    c.fail(root["sample_interval_max_s"], "sample_interval_max_s", "smaller than sample_interval_s");
  for (const auto* s : {&tb.accelerometer, &tb.gyroscope})
    if (s->supply_V.has_min() && s->supply_V.has_max() && !s->supply_V.within(tb.supply_V))
      c.fail(root["supply_V"], "supply_V", "outside the " + s->name + " operating supply range");
  return tb;
}

}  // namespace memsnav::io
