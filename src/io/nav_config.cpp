// YAML -> nav::NavConfig, table-driven: one entry per key (section, name, unit, range, where it goes),
// so loading, the wrong-unit diagnosis, the key list and format_nav_config cannot disagree.
#include "memsnav/io/nav_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

#include "memsnav/core/error.hpp"
#include "memsnav/io/data_dir.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/parse.hpp"
#include "yaml_util.hpp"

namespace memsnav::io {
namespace fs = std::filesystem;

namespace {

enum class Type { number, integer, text, vec3, ignored };

struct Entry {
  std::string section;  ///< "" = top level
  std::string key;
  std::string stem;  ///< the quantity without its unit ("gravity" of gravity_mps2); key when unitless
  std::string unit;  ///< shown in messages and comments; "" = dimensionless
  std::string help;
  Type type = Type::number;
  double min = 0.0;
  bool min_exclusive = false;
  double max = std::numeric_limits<double>::infinity();
  std::function<double&(nav::NavConfig&)> num;
  std::function<std::string&(nav::NavConfig&)> str;
  std::function<Eigen::Vector3d&(nav::NavConfig&)> vec;
  std::function<void(nav::NavConfig&, long long)> set_int;
  std::function<long long(const nav::NavConfig&)> get_int;
  std::vector<std::string> choices;  ///< text keys with a closed set of values
};

Entry number(std::string section, std::string key, std::string stem, std::string unit, std::string help,
             std::function<double&(nav::NavConfig&)> f, double min = 0.0, bool min_exclusive = false) {
  Entry e;
  e.section = std::move(section);
  e.key = std::move(key);
  e.stem = std::move(stem);
  e.unit = std::move(unit);
  e.help = std::move(help);
  e.num = std::move(f);
  e.min = min;
  e.min_exclusive = min_exclusive;
  return e;
}

using C = nav::NavConfig;

void add_top_and_front_end(std::vector<Entry>& v) {
  v.push_back(number(
      "", "gravity_mps2", "gravity", "m/s^2", "local gravity magnitude", [](C& c) -> double& { return c.gravity_mps2; },
      0.0, true));
  v.push_back(number("", "rate_hz", "rate", "Hz",
                     "nominal sample rate; 0 = from the timestamps (a given rate is checked against them)",
                     [](C& c) -> double& { return c.rate_hz; }));
  v.push_back(number("", "align_s", "align", "s", "still time at the start used for roll/pitch and bias alignment",
                     [](C& c) -> double& { return c.align_s; }));
  {
    Entry e;
    e.key = "align_gyro_bias";
    e.stem = "align_gyro_bias";
    e.help = "initial gyro bias of ins/zupt-ins: auto (ins: window, zupt-ins: zero) | window (the alignment mean rate) | zero";
    e.type = Type::text;
    e.choices = {"auto", "window", "zero"};
    e.str = [](C& c) -> std::string& { return c.align_gyro_bias; };
    v.push_back(e);
  }
  {
    Entry e;
    e.key = "smoother";
    e.stem = "smoother";
    e.help = "none | rts: a recorded file is smoothed backward after the forward pass (ins, zupt-ins; offline)";
    e.type = Type::text;
    e.choices = {"none", "rts"};
    e.str = [](C& c) -> std::string& { return c.smoother; };
    v.push_back(e);
  }
  v.push_back(number("", "gyro_bias_sigma_radps", "gyro_bias_sigma", "rad/s",
                     "1-sigma of the initial gyro bias of ins/zupt-ins; 0 = the method's default (ins 1e-3, zupt-ins 1e-4)",
                     [](C& c) -> double& { return c.gyro_bias_sigma_radps; }));
  v.push_back(number("", "threshold_mps2", "threshold", "m/s^2",
                     "legacy: |a| below this is zeroed (report 5.2.4: 0.15); 0 = off",
                     [](C& c) -> double& { return c.threshold_mps2; }));
  {
    Entry e;
    e.key = "adc_bits";
    e.section = "front_end";
    e.stem = "adc";
    e.unit = "bits";
    e.help = "ADC resolution (counts 0 .. 2^bits - 1)";
    e.type = Type::integer;
    e.min = 1;
    e.max = 31;
    e.set_int = [](C& c, long long x) { c.front_end.adc_bits = static_cast<int>(x); };
    e.get_int = [](const C& c) { return static_cast<long long>(c.front_end.adc_bits); };
    v.push_back(e);
  }
  v.push_back(number(
      "front_end", "vref_V", "vref", "V", "ADC full scale", [](C& c) -> double& { return c.front_end.vref_V; }, 0.0,
      true));
  for (const bool acc : {true, false}) {
    Entry e;
    e.section = "front_end";
    e.key = acc ? "acc_sf_V_per_g" : "gyro_sf_V_per_dps";
    e.stem = acc ? "acc_sf" : "gyro_sf";
    e.unit = acc ? "V/g" : "V/(deg/s)";
    e.help = acc ? "accelerometer sensitivity, one number or [x, y, z] (ADXL203: 1.000)"
                 : "gyro sensitivity, one number or [x, y, z] (ADXRS150: 0.0125)";
    e.type = Type::vec3;
    e.min_exclusive = true;
    if (acc)
      e.vec = [](C& c) -> Eigen::Vector3d& { return c.front_end.acc_sf_V_per_g; };
    else
      e.vec = [](C& c) -> Eigen::Vector3d& { return c.front_end.gyro_sf_V_per_dps; };
    v.push_back(e);
  }
}

void add_noise_and_detector(std::vector<Entry>& v) {
  v.push_back(number("noise", "accelerometer_noise_density", "accelerometer_noise_density", "m/s^2/sqrt(Hz)",
                     "velocity random walk (Kalibr name and unit)",
                     [](C& c) -> double& { return c.noise.accelerometer_noise_density; }));
  v.push_back(number("noise", "accelerometer_random_walk", "accelerometer_random_walk", "m/s^3/sqrt(Hz)",
                     "accelerometer bias random walk (Kalibr)",
                     [](C& c) -> double& { return c.noise.accelerometer_random_walk; }));
  v.push_back(number("noise", "gyroscope_noise_density", "gyroscope_noise_density", "rad/s/sqrt(Hz)",
                     "angle random walk (Kalibr)", [](C& c) -> double& { return c.noise.gyroscope_noise_density; }));
  v.push_back(number("noise", "gyroscope_random_walk", "gyroscope_random_walk", "rad/s^2/sqrt(Hz)",
                     "gyro bias random walk (Kalibr)", [](C& c) -> double& { return c.noise.gyroscope_random_walk; }));
  {
    Entry e;
    e.section = "detector";
    e.key = "kind";
    e.stem = "kind";
    e.help = "zero-velocity detector: shoe | ared | amv | mag | adaptive | auto (zupt-ins on a recorded file: "
             "the SHOE threshold chosen from the recording, docs/nav_ins.md)";
    e.type = Type::text;
    e.choices = {"shoe", "ared", "amv", "mag", "adaptive", "auto"};
    e.str = [](C& c) -> std::string& { return c.detector.kind; };
    v.push_back(e);
  }
  {
    Entry e;
    e.section = "detector";
    e.key = "window_samples";
    e.stem = "window";
    e.unit = "samples";
    e.help = "samples in the test window";
    e.type = Type::integer;
    e.min = 1;
    e.max = 1e6;
    e.set_int = [](C& c, long long x) { c.detector.window = static_cast<std::size_t>(x); };
    e.get_int = [](const C& c) { return static_cast<long long>(c.detector.window); };
    v.push_back(e);
  }
  v.push_back(number("detector", "threshold", "threshold", "",
                     "in the statistic's own dimensionless units; 0 = the kind's documented default",
                     [](C& c) -> double& { return c.detector.threshold; }));
  v.push_back(number("detector", "sigma_a_mps2", "sigma_a", "m/s^2",
                     "accelerometer noise per sample for the statistic; 0 = from noise (ins, zupt-ins: 0.01 m/s^2)",
                     [](C& c) -> double& { return c.detector.sigma_a_mps2; }));
  v.push_back(number("detector", "sigma_w_radps", "sigma_w", "rad/s",
                     "gyro noise per sample for the statistic; 0 = from noise (ins, zupt-ins: 0.1 deg/s)",
                     [](C& c) -> double& { return c.detector.sigma_w_radps; }));
  v.push_back(number("detector", "min_still_s", "min_still", "s", "a stance shorter than this is ignored",
                     [](C& c) -> double& { return c.detector.min_still_s; }));
}

void add_detector_tuning_and_saturation(std::vector<Entry>& v) {
  v.push_back(number(
      "detector", "hysteresis", "hysteresis", "",
      "leave a stance only when the statistic exceeds threshold * hysteresis (>= 1)",
      [](C& c) -> double& { return c.detector.hysteresis; }, 1.0));
  v.push_back(number(
      "detector", "adaptive_horizon_s", "adaptive_horizon", "s",
      "adaptive: span of the running min/max of log10 of the statistic",
      [](C& c) -> double& { return c.detector.adaptive_horizon_s; }, 0.0, true));
  v.push_back(number("detector", "threshold_floor", "threshold_floor", "",
                     "adaptive: lowest threshold; auto: lowest candidate (statistic units); 0 = documented default",
                     [](C& c) -> double& { return c.detector.threshold_floor; }));
  v.push_back(number("detector", "threshold_ceiling", "threshold_ceiling", "",
                     "adaptive: highest threshold; auto: highest candidate (statistic units); 0 = documented default",
                     [](C& c) -> double& { return c.detector.threshold_ceiling; }));
  v.push_back(number("saturation", "acc_excess_sigma_mps2", "acc_excess_sigma", "m/s^2",
                     "1-sigma of what a clipped accelerometer axis may hide",
                     [](C& c) -> double& { return c.saturation.acc_excess_sigma_mps2; }));
  v.push_back(number("saturation", "gyro_excess_sigma_radps", "gyro_excess_sigma", "rad/s",
                     "1-sigma of what a clipped gyro axis may hide",
                     [](C& c) -> double& { return c.saturation.gyro_excess_sigma_radps; }));
  v.push_back(number("saturation", "hold_off_s", "hold_off", "s",
                     "no zero-velocity / zero-angular-rate update within this time after a clipped sample",
                     [](C& c) -> double& { return c.saturation.hold_off_s; }));
  Entry f = number("saturation", "max_clipped_fraction", "max_clipped_fraction", "",
                   "a record with a larger fraction of clipped samples is refused (0..1)",
                   [](C& c) -> double& { return c.saturation.max_clipped_fraction; });
  f.max = 1.0;
  v.push_back(f);
}

// The 3-D filters' least process noise (NavConfig::process_floor), Kalibr's names and units.
void add_process_floor(std::vector<Entry>& v) {
  v.push_back(number("process_floor", "accelerometer_noise_density", "accelerometer_noise_density",
                     "m/s^2/sqrt(Hz)", "least velocity random walk of the 3-D filters (a foot's unmodelled dynamics)",
                     [](C& c) -> double& { return c.process_floor.accelerometer_noise_density; }));
  v.push_back(number("process_floor", "accelerometer_random_walk", "accelerometer_random_walk", "m/s^3/sqrt(Hz)",
                     "least accelerometer bias random walk of the 3-D filters",
                     [](C& c) -> double& { return c.process_floor.accelerometer_random_walk; }));
  v.push_back(number("process_floor", "gyroscope_noise_density", "gyroscope_noise_density", "rad/s/sqrt(Hz)",
                     "least angle random walk of the 3-D filters",
                     [](C& c) -> double& { return c.process_floor.gyroscope_noise_density; }));
  v.push_back(number("process_floor", "gyroscope_random_walk", "gyroscope_random_walk", "rad/s^2/sqrt(Hz)",
                     "least gyro bias random walk of the 3-D filters",
                     [](C& c) -> double& { return c.process_floor.gyroscope_random_walk; }));
}

void add_aiding_pdr_and_kalibr(std::vector<Entry>& v) {
  v.push_back(number(
      "aiding", "zupt_sigma_mps", "zupt_sigma", "m/s", "zero-velocity update, per axis",
      [](C& c) -> double& { return c.aiding.zupt_sigma_mps; }, 0.0, true));
  v.push_back(number(
      "aiding", "zaru_sigma_radps", "zaru_sigma", "rad/s", "zero-angular-rate update, per axis",
      [](C& c) -> double& { return c.aiding.zaru_sigma_radps; }, 0.0, true));
  v.push_back(number(
      "aiding", "heading_hold_sigma_rad", "heading_hold_sigma", "rad", "heading hold while still",
      [](C& c) -> double& { return c.aiding.heading_hold_sigma_rad; }, 0.0, true));
  v.push_back(number(
      "aiding", "mag_sigma_rad", "mag_sigma", "rad", "magnetometer heading",
      [](C& c) -> double& { return c.aiding.mag_sigma_rad; }, 0.0, true));
  v.push_back(number("aiding", "mag_norm_tolerance", "mag_norm_tolerance", "",
                     "field-norm gate: |m| within this fraction of the reference",
                     [](C& c) -> double& { return c.aiding.mag_norm_tolerance; }));
  v.push_back(number("aiding", "mag_dip_tolerance_rad", "mag_dip_tolerance", "rad", "dip-angle gate",
                     [](C& c) -> double& { return c.aiding.mag_dip_tolerance_rad; }));
  v.push_back(number("aiding", "gate_chi2", "gate_chi2", "", "innovation gate (chi-square per update); 0 = off",
                     [](C& c) -> double& { return c.aiding.gate_chi2; }));
  v.push_back(number(
      "aiding", "foot_zaru_sigma_radps", "foot_zaru_sigma", "rad/s",
      "zero-angular-rate update of a foot-mounted unit (ins, zupt-ins): a foot rolls in stance",
      [](C& c) -> double& { return c.aiding.foot_zaru_sigma_radps; }, 0.0, true));
  v.push_back(number(
      "aiding", "fix_heading_sigma_rad", "fix_heading_sigma", "rad",
      "heading uncertainty opened at the first position fix when no magnetometer ties heading to north",
      [](C& c) -> double& { return c.aiding.fix_heading_sigma_rad; }, 0.0, true));
  v.push_back(number(
      "pdr", "weinberg_k", "weinberg_k", "m/(m/s^2)^(1/4)", "step length = k * (a_max - a_min)^(1/4)",
      [](C& c) -> double& { return c.pdr.weinberg_k; }, 0.0, true));
  v.push_back(number(
      "pdr", "min_step_s", "min_step", "s", "shortest step interval", [](C& c) -> double& { return c.pdr.min_step_s; },
      0.0, true));
  v.push_back(number(
      "pdr", "peak_mps2", "peak", "m/s^2", "minimum peak of |f| - g that counts as a step",
      [](C& c) -> double& { return c.pdr.peak_mps2; }, 0.0, true));
  // Kalibr's imu.yaml: accepted so that file can be given as is.
  for (const char* k : {"rostopic", "update_rate"}) {
    Entry e;
    e.key = k;
    e.stem = k;
    e.unit = std::string(k) == "update_rate" ? "Hz" : "";
    e.help = "Kalibr imu.yaml key, ignored (the noise densities do not depend on the rate)";
    e.type = Type::ignored;
    v.push_back(e);
  }
  {
    Entry e;
    e.key = "description";
    e.stem = "description";
    e.help = "free text";
    e.type = Type::ignored;
    v.push_back(e);
  }
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> t = [] {
    std::vector<Entry> v;
    add_top_and_front_end(v);
    add_noise_and_detector(v);
    add_detector_tuning_and_saturation(v);
    add_aiding_pdr_and_kalibr(v);
    add_process_floor(v);
    return v;
  }();
  return t;
}

const std::vector<std::string>& sections() {
  static const std::vector<std::string> s{"front_end", "noise", "process_floor", "detector", "aiding", "saturation", "pdr"};
  return s;
}

std::string path_of(const std::string& section, const std::string& key) {
  return section.empty() ? key : section + "." + key;
}

std::string keys_of(const std::string& section) {
  std::string s;
  for (const auto& e : entries())
    if (e.section == section) s += (s.empty() ? "" : ", ") + e.key;
  if (section.empty()) {
    for (const auto& sec : sections()) s += ", " + sec + ":";
    s += ", channel_map:";
  }
  return s;
}

bool is_number(const std::string& s) {
  try {
    (void)parse_double(s, "", 0, "");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::string unit_after(const Entry& e) { return e.unit.empty() ? "" : " " + e.unit; }

std::string unit_text(const Entry& e) { return e.unit.empty() ? "dimensionless" : e.unit; }

struct Loader {
  std::string file;
  std::optional<ChannelMap>* channel_map = nullptr;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    throw InputError(file, line_of(n), key, msg);
  }

  double value_number(const YAML::Node& n, const Entry& e, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a number in " + unit_text(e));
    const std::string& s = n.Scalar();
    // "9.8 m/s^2": the unit belongs in the key's name, the value is the number alone.
    const auto sp = s.find_first_of(" \t");
    if (sp != std::string::npos && sp > 0 && is_number(s.substr(0, sp)))
      fail(n, path, "'" + s + "': write the number alone; the key's unit is " + unit_text(e) + " (its name says so)");
    const double v = parse_double(s, file, line_of(n), path);
    if (e.min_exclusive ? !(v > e.min) : !(v >= e.min))
      fail(
          n, path,
          "must be " + std::string(e.min_exclusive ? "> " : ">= ") + shown(e.min) + unit_after(e) + " (got " + s + ")");
    if (v > e.max) fail(n, path, "must be <= " + shown(e.max) + unit_after(e) + " (got " + s + ")");
    return v;
  }

  static std::string shown(double v) {
    char buf[40];
    return std::string(buf, format_double(v, buf));
  }

  void apply(const Entry& e, const YAML::Node& n, const std::string& path, nav::NavConfig& c) const {
    switch (e.type) {
      case Type::number:
        e.num(c) = value_number(n, e, path);
        break;
      case Type::integer: {
        if (!n.IsScalar()) fail(n, path, "expected an integer (" + unit_text(e) + ")");
        const long long v = parse_integer(n.Scalar(), file, line_of(n), path);
        if (static_cast<double>(v) < e.min || static_cast<double>(v) > e.max)
          fail(n, path,
               "must be " + shown(e.min) + " .. " + shown(e.max) + unit_after(e) + " (got " + n.Scalar() + ")");
        e.set_int(c, v);
        break;
      }
      case Type::text: {
        if (!n.IsScalar()) fail(n, path, "expected a string");
        const std::string& s = n.Scalar();
        if (!e.choices.empty() && std::find(e.choices.begin(), e.choices.end(), s) == e.choices.end()) {
          std::string list;
          for (const auto& ch : e.choices) list += (list.empty() ? "" : ", ") + ch;
          fail(n, path, "unknown value '" + s + "' (one of: " + list + ")");
        }
        e.str(c) = s;
        break;
      }
      case Type::vec3: {
        Eigen::Vector3d v;
        if (n.IsSequence()) {
          if (n.size() != 3) fail(n, path, "expected one number or [x, y, z] in " + e.unit);
          for (std::size_t i = 0; i < 3; ++i)
            v[static_cast<Eigen::Index>(i)] = value_number(n[i], e, path + "[" + std::to_string(i) + "]");
        } else {
          v.setConstant(value_number(n, e, path));
        }
        e.vec(c) = v;
        break;
      }
      case Type::ignored:
        if (!n.IsScalar()) fail(n, path, "expected a single value");
        break;
    }
  }

  // A key that is not in the table: the most useful of "wrong unit", "unit missing", "wrong section",
  // "unknown".
  [[noreturn]] void unknown(const YAML::Node& key_node, const std::string& section, const std::string& key) const {
    const std::string path = path_of(section, key);
    for (const auto& e : entries()) {
      if (e.section != section || e.stem == e.key || e.type == Type::ignored) continue;
      if (key == e.stem)
        fail(key_node, path, "the unit is missing from the key: write " + e.key + " (" + unit_text(e) + ")");
      if (key.rfind(e.stem + "_", 0) == 0)
        fail(key_node, path,
             "wrong unit '" + key.substr(e.stem.size() + 1) + "': " + e.stem + " is given as " + e.key + " (" +
                 unit_text(e) + ")");
    }
    for (const auto& e : entries()) {
      if (e.section == section) continue;
      if (e.key == key || (e.stem != e.key && key.rfind(e.stem + "_", 0) == 0 && e.type != Type::ignored))
        fail(key_node, path,
             "unknown key here: " + e.key + " belongs " +
                 (e.section.empty() ? "at the top level" : "under " + e.section + ":"));
    }
    fail(key_node, path,
         "unknown key (keys" + (section.empty() ? std::string() : " in " + section) + ": " + keys_of(section) + ")");
  }

  const Entry* find(const std::string& section, const std::string& key) const {
    for (const auto& e : entries())
      if (e.section == section && e.key == key) return &e;
    // Kalibr's imu.yaml is flat: its noise keys are accepted at the top level too.
    if (section.empty())
      for (const auto& e : entries())
        if (e.section == "noise" && e.key == key) return &e;
    return nullptr;
  }

  void section(const YAML::Node& map, const std::string& name, nav::NavConfig& c, std::set<std::string>& seen) const {
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, name, "keys must be names");
      const std::string key = it->first.Scalar();
      if (name.empty() && std::find(sections().begin(), sections().end(), key) != sections().end()) {
        if (it->second.IsNull()) continue;  // an empty section
        if (!it->second.IsMap()) fail(it->second, key, "expected a mapping (the " + key + " section)");
        section(it->second, key, c, seen);
        continue;
      }
      if (name.empty() && key == "channel_map") {
        if (!channel_map) fail(it->first, key, "a column map is not used here (memsnav navigate and evaluate read it)");
        if (!seen.insert(key).second) fail(it->first, key, "given twice");
        YAML::Emitter em;
        em << it->second;
        *channel_map =
            channel_map_from_yaml(em.c_str(), file + ":" + std::to_string(line_of(it->first)) + " (channel_map)");
        continue;
      }
      const Entry* e = find(name, key);
      if (!e) unknown(it->first, name, key);
      const std::string canonical = path_of(e->section, e->key);
      if (!seen.insert(canonical).second) fail(it->first, path_of(name, key), "given twice (" + canonical + ")");
      apply(*e, it->second, path_of(name, key), c);
    }
  }
};

fs::path bundled_dir() { return data_path("data/nav"); }

}  // namespace

nav::NavConfig parse_nav_config(const std::string& text, const std::string& source_name, const nav::NavConfig& base,
                                std::optional<ChannelMap>* channel_map) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source_name, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0, "",
                     "YAML syntax error: " + e.msg);
  }
  nav::NavConfig c = base;
  if (root.IsNull()) return c;  // an empty file changes nothing
  const Loader l{source_name, channel_map};
  if (!root.IsMap()) l.fail(root, "", "a navigation configuration must be a YAML mapping (key: value lines)");
  std::set<std::string> seen;
  l.section(root, "", c, seen);
  return c;
}

nav::NavConfig load_nav_config(const fs::path& path, const nav::NavConfig& base,
                               std::optional<ChannelMap>* channel_map) {
  return parse_nav_config(read_text_file(path), path.string(), base, channel_map);
}

std::string format_nav_config(const nav::NavConfig& config) {
  nav::NavConfig c = config;
  std::ostringstream o;
  const auto value = [&](const Entry& e) -> std::string {
    switch (e.type) {
      case Type::number:
        return Loader::shown(e.num(c));
      case Type::integer:
        return std::to_string(e.get_int(c));
      case Type::text:
        return e.str(c);
      case Type::vec3: {
        const Eigen::Vector3d& v = e.vec(c);
        if (v.x() == v.y() && v.y() == v.z()) return Loader::shown(v.x());
        return "[" + Loader::shown(v.x()) + ", " + Loader::shown(v.y()) + ", " + Loader::shown(v.z()) + "]";
      }
      case Type::ignored:
        return "";
    }
    return "";
  };
  const auto write = [&](const std::string& section, const std::string& indent) {
    for (const auto& e : entries()) {
      if (e.section != section || e.type == Type::ignored) continue;
      o << indent << e.key << ": " << value(e) << "   # " << (e.unit.empty() ? "" : e.unit + ": ") << e.help << "\n";
    }
  };
  write("", "");
  for (const auto& s : sections()) {
    o << s << ":\n";
    write(s, "  ");
  }
  return o.str();
}

std::vector<std::string> bundled_nav_configs() {
  std::vector<std::string> out;
  std::error_code ec;
  fs::path dir;
  try {
    dir = bundled_dir();
  } catch (const InputError&) {
    return out;  // no data folder: no bundled configurations (help texts say "none")
  }
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& de : fs::directory_iterator(dir, ec))
    if (de.path().extension() == ".yaml") out.push_back(de.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

fs::path resolve_nav_config(const std::string& arg) {
  std::error_code ec;
  if (fs::exists(arg, ec)) return arg;
  const bool bare =
      arg.find('/') == std::string::npos && fs::path(arg).extension() != ".yaml" && fs::path(arg).extension() != ".yml";
  if (bare) {
    const fs::path p = bundled_dir() / (arg + ".yaml");
    if (fs::exists(p, ec)) return p;
  }
  std::string names;
  for (const auto& n : bundled_nav_configs()) names += (names.empty() ? "" : ", ") + n;
  throw InputError(arg, 0, "",
                   "no such configuration file (bundled configurations: " + (names.empty() ? "none" : names) + ")");
}

std::vector<std::string> nav_config_keys() {
  std::vector<std::string> out;
  for (const auto& e : entries()) out.push_back(path_of(e.section, e.key));
  out.emplace_back("channel_map");
  return out;
}

}  // namespace memsnav::io
