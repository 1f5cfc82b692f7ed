#include "memsnav/io/speccheck_measurements.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {
namespace {

using speccheck::kNaN;

struct MeasurementCtx {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    const auto m = n.Mark();
    throw InputError(file, m.line >= 0 ? static_cast<std::size_t>(m.line + 1) : 0, key, msg);
  }
};

void check_keys(const MeasurementCtx& c, const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) {
  if (!map.IsMap()) c.fail(map, where, "expected a mapping");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) c.fail(kv.first, where, "a key must be a plain name");  // as<> would throw
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      c.fail(kv.first, where + "." + k, "unknown key (allowed: " + list + ")");
    }
  }
}

double number(const MeasurementCtx& c, const YAML::Node& map, const std::string& where, const std::string& key, bool required) {
  const YAML::Node n = map[key];
  if (!n) {
    if (required) c.fail(map, where + "." + key, "missing required key");
    return kNaN;
  }
  if (!n.IsScalar()) c.fail(n, where + "." + key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(n, where + "." + key, "'" + n.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) c.fail(n, where + "." + key, "must be finite");
  return v;
}

double volts(const MeasurementCtx& c, const YAML::Node& map, const std::string& where, const std::string& key, bool required) {
  const double v = number(c, map, where, key, required);
  if (!std::isnan(v) && (v < 0.0 || v > 50.0)) c.fail(map[key], where + "." + key, "voltage outside 0..50 V");
  return v;
}

std::string text(const MeasurementCtx& c, const YAML::Node& map, const std::string& where, const std::string& key, bool required) {
  const YAML::Node n = map[key];
  if (!n) {
    if (required) c.fail(map, where + "." + key, "missing required key");
    return "";
  }
  if (!n.IsScalar()) c.fail(n, where + "." + key, "expected text");
  return n.Scalar();
}

sensor::SensorKind kind_of(const MeasurementCtx& c, const YAML::Node& map, const std::string& where) {
  const std::string k = text(c, map, where, "kind", true);
  if (k == "accelerometer") return sensor::SensorKind::accelerometer;
  if (k == "gyroscope") return sensor::SensorKind::gyroscope;
  c.fail(map["kind"], where + ".kind", "expected accelerometer or gyroscope");
}

YAML::Node seq(const MeasurementCtx& c, const YAML::Node& root, const std::string& key) {
  const YAML::Node n = root[key];
  if (n && !n.IsSequence()) c.fail(n, key, "expected a list");
  return n;
}

// Every entry of the optional list `key` through parse(c, entry, "key[i]"), appended to out.
template <class T, class Parse>
void read_list(const MeasurementCtx& c, const YAML::Node& root, const std::string& key, std::vector<T>& out, Parse parse) {
  if (auto s = seq(c, root, key)) {
    std::size_t i = 0;
    for (const auto& e : s) out.push_back(parse(c, e, key + "[" + std::to_string(i++) + "]"));
  }
}

// Zero-g output of one axis.
speccheck::ZeroGMeasurement zero_g_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "axis", "mean_V", "conf_V", "min_V", "max_V", "samples", "source"});
  speccheck::ZeroGMeasurement z;
  z.device = text(c, e, w, "device", true);
  z.axis = text(c, e, w, "axis", true);
  z.mean_V = volts(c, e, w, "mean_V", true);
  z.conf_V = number(c, e, w, "conf_V", false);
  z.min_V = volts(c, e, w, "min_V", false);
  z.max_V = volts(c, e, w, "max_V", false);
  if (!std::isnan(z.min_V) && !std::isnan(z.max_V) && (z.min_V > z.mean_V || z.mean_V > z.max_V))
    c.fail(e, w, "mean_V must lie between min_V and max_V");
  const double n = number(c, e, w, "samples", false);
  if (!std::isnan(n)) {
    // 1e12: far more than any recording, and exactly representable as size_t (a larger value would not be).
    if (n < 1.0 || n != std::floor(n) || n > 1e12)
      c.fail(e["samples"], w + ".samples", "must be a positive integer (at most 1e12)");
    z.samples = static_cast<std::size_t>(n);
  }
  z.source = text(c, e, w, "source", false);
  return z;
}

// -1 g / 0 g / +1 g outputs of one axis.
speccheck::OneGMeasurement one_g_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "axis", "minus_g_V", "zero_g_V", "plus_g_V", "minus_conf_V", "zero_conf_V",
                       "plus_conf_V", "orientation", "source"});
  speccheck::OneGMeasurement o;
  o.device = text(c, e, w, "device", true);
  o.axis = text(c, e, w, "axis", true);
  o.minus_g_V = volts(c, e, w, "minus_g_V", true);
  o.zero_g_V = volts(c, e, w, "zero_g_V", true);
  o.plus_g_V = volts(c, e, w, "plus_g_V", true);
  o.minus_conf_V = number(c, e, w, "minus_conf_V", false);
  o.zero_conf_V = number(c, e, w, "zero_conf_V", false);
  o.plus_conf_V = number(c, e, w, "plus_conf_V", false);
  const double ori = number(c, e, w, "orientation", false);
  if (!std::isnan(ori)) {
    if (ori != 1.0 && ori != -1.0) c.fail(e["orientation"], w + ".orientation", "must be +1 or -1");
    o.orientation = static_cast<int>(ori);
  }
  o.source = text(c, e, w, "source", false);
  return o;
}

// Gyro null output.
speccheck::GyroNullMeasurement gyro_null_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "null_V", "conf_V", "source"});
  speccheck::GyroNullMeasurement g;
  g.device = text(c, e, w, "device", true);
  g.null_V = volts(c, e, w, "null_V", true);
  g.conf_V = number(c, e, w, "conf_V", false);
  g.source = text(c, e, w, "source", false);
  return g;
}

// Gyro output at rest and at a known rate.
speccheck::GyroRateMeasurement gyro_rate_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "null_V", "rate_V", "rate_dps", "null_conf_V", "rate_conf_V", "source"});
  speccheck::GyroRateMeasurement g;
  g.device = text(c, e, w, "device", true);
  g.null_V = volts(c, e, w, "null_V", true);
  g.rate_V = volts(c, e, w, "rate_V", true);
  g.rate_dps = number(c, e, w, "rate_dps", true);
  if (g.rate_dps == 0.0) c.fail(e["rate_dps"], w + ".rate_dps", "must be non-zero");
  g.null_conf_V = number(c, e, w, "null_conf_V", false);
  g.rate_conf_V = number(c, e, w, "rate_conf_V", false);
  g.source = text(c, e, w, "source", false);
  return g;
}

// Output with a self-test pin low and high.
speccheck::SelfTestMeasurement self_test_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "axis", "kind", "pin", "low_V", "high_V", "low_conf_V", "high_conf_V", "source"});
  speccheck::SelfTestMeasurement t;
  t.device = text(c, e, w, "device", true);
  t.kind = kind_of(c, e, w);
  t.axis = text(c, e, w, "axis", false);
  if (t.axis.empty()) t.axis = t.kind == sensor::SensorKind::gyroscope ? "Z" : "X";
  t.pin = text(c, e, w, "pin", true);
  t.low_V = volts(c, e, w, "low_V", true);
  t.high_V = volts(c, e, w, "high_V", true);
  t.low_conf_V = number(c, e, w, "low_conf_V", false);
  t.high_conf_V = number(c, e, w, "high_conf_V", false);
  t.source = text(c, e, w, "source", false);
  return t;
}

// Noise density (SI inside: m/s^2 or rad/s per sqrt(Hz)).
speccheck::NoiseMeasurement noise_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "axis", "kind", "density_ug_per_sqrt_hz", "density_dps_per_sqrt_hz", "conf",
                       "f1_hz", "f2_hz", "note", "source"});
  speccheck::NoiseMeasurement n;
  n.device = text(c, e, w, "device", true);
  n.axis = text(c, e, w, "axis", true);
  n.kind = kind_of(c, e, w);
  const bool acc = n.kind == sensor::SensorKind::accelerometer;
  const std::string key = acc ? "density_ug_per_sqrt_hz" : "density_dps_per_sqrt_hz";
  const double k = acc ? units::ug_to_mps2(1.0) : units::dps_to_radps(1.0);
  n.density_si = number(c, e, w, key, true) * k;
  if (!(n.density_si > 0.0)) c.fail(e[key], w + "." + key, "must be > 0");
  n.conf_si = number(c, e, w, "conf", false) * k;
  n.f1_hz = number(c, e, w, "f1_hz", false);
  n.f2_hz = number(c, e, w, "f2_hz", false);
  n.note = text(c, e, w, "note", false);
  n.source = text(c, e, w, "source", false);
  return n;
}

// Zero drift over temperature (V/K, K).
speccheck::TempcoMeasurement tempco_entry(const MeasurementCtx& c, const YAML::Node& e, const std::string& w) {
  check_keys(c, e, w, {"device", "axis", "kind", "slope_mV_per_degC", "conf_mV_per_degC", "T_lo_degC", "T_hi_degC",
                       "source"});
  speccheck::TempcoMeasurement t;
  t.device = text(c, e, w, "device", true);
  t.axis = text(c, e, w, "axis", true);
  t.kind = kind_of(c, e, w);
  t.slope_V_per_K = units::mV_to_V(number(c, e, w, "slope_mV_per_degC", true));
  t.conf_V_per_K = units::mV_to_V(number(c, e, w, "conf_mV_per_degC", false));
  t.T_lo_K = units::degC_to_K(number(c, e, w, "T_lo_degC", false));
  t.T_hi_K = units::degC_to_K(number(c, e, w, "T_hi_degC", false));
  t.source = text(c, e, w, "source", false);
  return t;
}

}  // namespace

SpecMeasurementsFile parse_spec_measurements(const std::string& yaml_text, const std::string& source_name) {
  MeasurementCtx c{source_name};
  check_utf8(yaml_text, source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source_name, static_cast<std::size_t>(e.mark.line + 1), "", "YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source_name, 0, "", "expected a YAML mapping at the top level");
  check_keys(c, root, "",
             {"format_version", "type", "title", "source", "accelerometer_profile", "gyroscope_profile", "supply_V",
              "zero_g", "one_g", "gyro_null", "gyro_rate", "self_test", "noise", "tempco"});
  if (text(c, root, "", "type", true) != "spec-measurements")
    c.fail(root["type"], "type", "expected 'spec-measurements'");
  if (number(c, root, "", "format_version", true) != 1.0) c.fail(root["format_version"], "format_version", "only version 1 is known");
  SpecMeasurementsFile f;
  f.file = source_name;
  auto& m = f.measurements;
  m.title = text(c, root, "", "title", false);
  f.accelerometer_profile = text(c, root, "", "accelerometer_profile", false);
  f.gyroscope_profile = text(c, root, "", "gyroscope_profile", false);
  if (root["supply_V"]) {
    m.supply_V = volts(c, root, "", "supply_V", true);
    if (!(m.supply_V > 0.0)) c.fail(root["supply_V"], "supply_V", "must be > 0");
  }
  read_list(c, root, "zero_g", m.zero_g, zero_g_entry);
  read_list(c, root, "one_g", m.one_g, one_g_entry);
  read_list(c, root, "gyro_null", m.gyro_null, gyro_null_entry);
  read_list(c, root, "gyro_rate", m.gyro_rate, gyro_rate_entry);
  read_list(c, root, "self_test", m.self_test, self_test_entry);
  read_list(c, root, "noise", m.noise, noise_entry);
  read_list(c, root, "tempco", m.tempco, tempco_entry);
  return f;
}

SpecMeasurementsFile load_spec_measurements(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot open measurements file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_spec_measurements(ss.str(), path.string());
}

namespace {
std::string cell(double v, int prec) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
// Enough decimals for the unit's scale: V to 4 places (mV visible), mV-scale figures to 1-3.
int spec_precision_for(const std::string& unit) {
  if (unit == "V") return 4;
  if (unit == "deg/s/sqrt(Hz)") return 4;
  if (unit == "mV/(deg/s)" || unit == "mg/degC" || unit == "mV/degC") return 3;
  if (unit == "MOhm") return 2;
  return 1;
}
std::string pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }
std::string lpad(const std::string& s, std::size_t w) { return s.size() >= w ? s : std::string(w - s.size(), ' ') + s; }
nlohmann::json jnum(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }
}  // namespace

std::string format_spec_table(const std::vector<speccheck::CheckLine>& lines) {
  std::ostringstream o;
  o << lpad("#", 3) << " " << pad("test", 34) << pad("device", 17) << pad("axis", 5) << pad("condition", 14) << lpad("measured", 10) << "  "
    << pad("unit", 15) << lpad("+-95%", 8) << lpad("min", 9) << lpad("typ", 9) << lpad("max", 9) << "  "
    << pad("verdict", 8) << "rule\n";
  std::size_t idx = 0;
  for (const auto& l : lines) {
    const int p = spec_precision_for(l.unit);
    o << lpad(std::to_string(++idx), 3) << " " << pad(l.test, 34) << pad(l.device, 17) << pad(l.axis, 5) << pad(l.condition, 14) << lpad(cell(l.measured, p), 10)
      << "  " << pad(l.unit, 15) << lpad(cell(l.confidence, p + 1), 8) << lpad(cell(l.limits.min, p), 9)
      << lpad(cell(l.limits.typ, p), 9) << lpad(cell(l.limits.max, p), 9) << "  " << pad(speccheck::to_string(l.verdict), 8)
      << l.rule;
    if (!l.note.empty()) o << " [" << l.note << "]";
    if (!l.source.empty()) o << " {" << l.source << "}";
    o << "\n";
  }
  const auto s = speccheck::summarize(lines);
  o << "summary: " << s.pass << " PASS, " << s.fail << " FAIL, " << s.info << " INFO ("
    << (s.fail == 0 ? "all checks pass" : "some checks fail") << "); +-95% '-' = confidence not known\n";
  return o.str();
}

nlohmann::json spec_to_json(const std::vector<speccheck::CheckLine>& lines) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& l : lines) {
    arr.push_back({{"test", l.test},
                   {"device", l.device},
                   {"axis", l.axis},
                   {"condition", l.condition},
                   {"measured", jnum(l.measured)},
                   {"confidence_95", jnum(l.confidence)},
                   {"unit", l.unit},
                   {"min", jnum(l.limits.min)},
                   {"typ", jnum(l.limits.typ)},
                   {"max", jnum(l.limits.max)},
                   {"rule", l.rule},
                   {"verdict", speccheck::to_string(l.verdict)},
                   {"source", l.source},
                   {"note", l.note}});
  }
  const auto s = speccheck::summarize(lines);
  return {{"lines", arr}, {"summary", {{"pass", s.pass}, {"fail", s.fail}, {"info", s.info}}}, {"all_pass", s.fail == 0}};
}

}  // namespace memsnav::io
