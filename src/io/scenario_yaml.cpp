// Scripted simulator paths as YAML (format in include/memsnav/io/scenario_yaml.hpp).
#include "memsnav/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/parse.hpp"
#include "yaml_util.hpp"

namespace memsnav::io {

namespace {

struct ScenarioCtx {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    throw InputError(file, line_of(n), key, msg);
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a number");
    const double v = parse_double(n.Scalar(), file, line_of(n), key);  // rejects NaN/inf and junk
    return v;
  }
  double nonneg(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v >= 0.0)) fail(n, key, "must be >= 0 (got " + n.Scalar() + ")");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0.0)) fail(n, key, "must be > 0 (got " + n.Scalar() + ")");
    return v;
  }
  /// Entries of a mapping; unknown keys (not in `allowed`) and duplicates rejected.
  void entries(const YAML::Node& map, const std::string& prefix, const std::set<std::string>& allowed,
               const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& f) const {
    if (!map.IsMap()) fail(map, prefix, "expected a mapping");
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string k = it->first.Scalar();
      const std::string path = prefix.empty() ? k : prefix + "." + k;
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(it->first, path, "unknown key (allowed: " + list + ")");
      }
      if (!seen.insert(k).second) fail(it->first, path, "duplicate key");
      f(k, it->second, path);
    }
  }
  void require(const YAML::Node& map, const std::string& prefix, const std::set<std::string>& keys) const {
    if (!map.IsMap()) fail(map, prefix, "expected a mapping");  // map[k] of a scalar throws YAML::BadSubscript
    for (const auto& k : keys)
      if (!map[k]) fail(map, prefix.empty() ? k : prefix + "." + k, "missing required key");
  }
};

sim::Segment parse_segment(const ScenarioCtx& c, const YAML::Node& item, const std::string& path) {
  if (!item.IsMap() || item.size() != 1)
    c.fail(item, path, "a segment is a mapping with one key: move, turn or wait");
  const auto it = item.begin();
  const std::string kind = it->first.Scalar();
  const YAML::Node body = it->second;
  const std::string p = path + "." + kind;
  sim::Segment s;
  if (kind == "wait") {
    s.kind = sim::Segment::Kind::wait;
    c.require(body, p, {"duration_s"});
    c.entries(body, p, {"duration_s"}, [&](const std::string&, const YAML::Node& v, const std::string& k) {
      s.duration_s = c.nonneg(v, k);
    });
  } else if (kind == "move") {
    s.kind = sim::Segment::Kind::move;
    s.ramp_s = 1.0;
    c.require(body, p, {"duration_s"});
    c.entries(body, p, {"dx_m", "dy_m", "duration_s", "ramp_s"},
              [&](const std::string& k, const YAML::Node& v, const std::string& kp) {
                if (k == "dx_m") s.dx_m = c.number(v, kp);
                else if (k == "dy_m") s.dy_m = c.number(v, kp);
                else if (k == "duration_s") s.duration_s = c.positive(v, kp);
                else s.ramp_s = c.nonneg(v, kp);
              });
    if (2.0 * s.ramp_s > s.duration_s) c.fail(body, p + ".ramp_s", "ramp longer than half the move duration");
  } else if (kind == "turn") {
    s.kind = sim::Segment::Kind::turn;
    s.ramp_s = 0.5;
    c.require(body, p, {"angle_deg", "rate_dps"});
    c.entries(body, p, {"angle_deg", "rate_dps", "ramp_s"},
              [&](const std::string& k, const YAML::Node& v, const std::string& kp) {
                if (k == "angle_deg") s.angle_rad = units::deg_to_rad(c.number(v, kp));
                else if (k == "rate_dps") s.rate_radps = units::dps_to_radps(c.positive(v, kp));
                else s.ramp_s = c.nonneg(v, kp);
              });
  } else {
    c.fail(it->first, p, "unknown segment kind (allowed: move, turn, wait)");
  }
  return s;
}

}  // namespace

std::unique_ptr<sim::Trajectory> ScenarioSpec::make() const { return sim::make_script(segments, common, name); }

ScenarioSpec parse_scenario(const std::string& yaml_text, const std::string& source_name) {
  const ScenarioCtx c{source_name};
  check_utf8(yaml_text, source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source_name, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0, "",
                     "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source_name, 0, "", "expected a YAML mapping at the top level");
  ScenarioSpec spec;
  c.require(root, "", {"segments"});
  c.entries(root, "",
            {"format_version", "type", "name", "description", "preroll_s", "postroll_s", "initial_heading_deg",
             "vibration", "segments"},
            [&](const std::string& k, const YAML::Node& v, const std::string& path) {
              if (k == "format_version") {
                if (!v.IsScalar() || v.Scalar() != "1") c.fail(v, path, "unsupported format_version (expected 1)");
              } else if (k == "type") {
                if (!v.IsScalar() || v.Scalar() != "scenario") c.fail(v, path, "expected 'scenario'");
              } else if (k == "name") {
                if (!v.IsScalar() || v.Scalar().empty()) c.fail(v, path, "expected a non-empty name");
                spec.name = v.Scalar();
              } else if (k == "description") {
                if (!v.IsScalar()) c.fail(v, path, "expected a string");
              } else if (k == "preroll_s") {
                spec.common.preroll_s = c.nonneg(v, path);
              } else if (k == "postroll_s") {
                spec.common.postroll_s = c.nonneg(v, path);
              } else if (k == "initial_heading_deg") {
                spec.common.initial_heading_rad = units::deg_to_rad(c.number(v, path));
              } else if (k == "vibration") {
                sim::Vibration vib;
                c.entries(v, path, {"along_mps2", "across_mps2", "frequency_hz"},
                          [&](const std::string& vk, const YAML::Node& vv, const std::string& vp) {
                            if (vk == "along_mps2") vib.along_mps2 = c.nonneg(vv, vp);
                            else if (vk == "across_mps2") vib.across_mps2 = c.nonneg(vv, vp);
                            else vib.frequency_hz = c.positive(vv, vp);
                          });
                spec.common.vibration = vib;
              } else {  // segments
                if (!v.IsSequence() || v.size() == 0) c.fail(v, path, "expected a non-empty list of segments");
                for (std::size_t i = 0; i < v.size(); ++i)
                  spec.segments.push_back(parse_segment(c, v[i], path + "[" + std::to_string(i) + "]"));
              }
            });
  // Anything the trajectory builder still rejects is a defect of the file.
  try {
    (void)spec.make();
  } catch (const std::invalid_argument& e) {
    throw InputError(source_name, line_of(root["segments"]), "segments", e.what());
  }
  return spec;
}

ScenarioSpec load_scenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

}  // namespace memsnav::io
