#include "memsnav/io/channel_map.hpp"

#include <algorithm>
#include <array>

#include <yaml-cpp/yaml.h>

#include "memsnav/core/error.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace {

constexpr std::array<std::string_view, 11> kOutputs{"acc_x",  "acc_y",  "acc_z", "gyro_x", "gyro_y", "gyro_z",
                                                    "mag_x",  "mag_y",  "mag_z", "temp",   "t"};

bool analog(Unit u) { return u == Unit::counts || u == Unit::V || u == Unit::mV; }

// The quantity an output stem measures, and whether analog (counts/V/mV) units may serve it.
std::pair<Quantity, bool> wanted(std::string_view out) {
  if (out.rfind("acc_", 0) == 0) return {Quantity::acceleration, true};
  if (out.rfind("gyro_", 0) == 0) return {Quantity::angular_rate, true};
  if (out.rfind("mag_", 0) == 0) return {Quantity::magnetic_field, false};
  if (out == "temp") return {Quantity::temperature, false};
  return {Quantity::time, false};
}

void check_unit(const std::string& out, Unit u, const std::string& file, std::size_t line) {
  const auto [q, analog_ok] = wanted(out);
  const UnitInfo ui = unit_info(u);
  if ((ui.physical || q == Quantity::time) && ui.quantity == q) return;
  if (analog_ok && analog(u)) return;
  throw InputError(file, line, out,
                   "unit '" + std::string(ui.label) + "' is not a " + std::string(quantity_name(q)) + " unit");
}

void add_entry(ChannelMap& m, ChannelMapEntry e, const std::string& where) {
  if (std::find(kOutputs.begin(), kOutputs.end(), e.channel) == kOutputs.end())
    throw InputError(where, 0, e.channel.empty() ? std::string("channel_map") : e.channel,
                     "unknown output channel '" + e.channel + "' (outputs: " + channel_map_outputs() + ")");
  if (m.find(e.channel)) throw InputError(where, 0, e.channel, "mapped twice");
  if (e.column.empty()) throw InputError(where, 0, e.channel, "no column name after '='");
  if (e.channel == "t" && e.sign < 0) throw InputError(where, 0, "t", "the time column cannot be negated");
  if (e.unit) check_unit(e.channel, *e.unit, where, 0);
  m.entries.push_back(std::move(e));
}

// "[-]COLUMN[:UNIT]" for output `out`.
ChannelMapEntry parse_source(const std::string& out, std::string_view src, const std::string& where) {
  ChannelMapEntry e;
  e.channel = out;
  src = trim(src);
  if (!src.empty() && src.front() == '-') {
    e.sign = -1.0;
    src = trim(src.substr(1));
  } else if (!src.empty() && src.front() == '+') {
    src = trim(src.substr(1));
  }
  const auto colon = src.rfind(':');
  if (colon != std::string_view::npos) {
    const std::string_view us = trim(src.substr(colon + 1));
    const auto u = unit_from_string(us);
    if (!u)
      throw InputError(where, 0, out,
                       "unknown unit '" + std::string(us) + "' (units: " + accepted_unit_suffixes() + ")");
    e.unit = *u;
    src = trim(src.substr(0, colon));
  }
  e.column = std::string(src);
  return e;
}

std::string yaml_scalar(const YAML::Node& n, const std::string& key, const std::string& where) {
  if (!n.IsScalar()) throw InputError(where, static_cast<std::size_t>(n.Mark().line + 1), key, "expected a text value");
  return n.as<std::string>();
}

}  // namespace

const ChannelMapEntry* ChannelMap::find(std::string_view channel) const {
  for (const auto& e : entries)
    if (e.channel == channel) return &e;
  return nullptr;
}

std::string ChannelMap::text() const {
  std::string s;
  for (const auto& e : entries) {
    if (!s.empty()) s += ", ";
    s += e.channel + "=" + (e.sign < 0 ? "-" : "") + e.column;
    if (e.unit) s += ":" + std::string(unit_suffix(*e.unit));
  }
  return s;
}

std::string channel_map_outputs() {
  std::string s;
  for (const auto o : kOutputs) s += (s.empty() ? "" : ", ") + std::string(o);
  return s;
}

ChannelMap parse_channel_map(std::string_view text, const std::string& where) {
  ChannelMap m;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view item = trim(text.substr(start, end - start));
    start = end + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string_view::npos)
      throw InputError(where, 0, "channel_map", "expected OUT=[-]COLUMN[:UNIT], got '" + std::string(item) + "'");
    const std::string out(trim(item.substr(0, eq)));
    add_entry(m, parse_source(out, item.substr(eq + 1), where), where);
  }
  if (m.entries.empty()) throw InputError(where, 0, "channel_map", "empty mapping (OUT=[-]COLUMN[:UNIT], ...)");
  return m;
}

ChannelMap channel_map_from_yaml(const std::string& yaml, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(where, static_cast<std::size_t>(e.mark.line + 1), "channel_map", "YAML: " + e.msg);
  }
  if (root.IsMap() && root["channels"]) root = root["channels"];
  if (root.IsScalar()) return parse_channel_map(root.as<std::string>(), where);
  if (!root.IsMap())
    throw InputError(where, 0, "channel_map", "expected a mapping OUT: \"[-]COLUMN[:UNIT]\" or the text form");
  ChannelMap m;
  for (const auto& kv : root) {
    // A YAML key may itself be a mapping or a list ("? {a: b}: ..."): a channel name is a scalar.
    if (!kv.first.IsScalar())
      throw InputError(where, static_cast<std::size_t>(kv.first.Mark().line + 1), "channel_map",
                       "a key must be a channel name (" + channel_map_outputs() + "), not a mapping or a list");
    const std::string out = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    const auto line = static_cast<std::size_t>(v.Mark().line + 1);
    try {
      if (v.IsScalar()) {
        add_entry(m, parse_source(out, v.as<std::string>(), where), where);
        continue;
      }
      if (!v.IsMap()) throw InputError(where, line, out, "expected \"[-]COLUMN[:UNIT]\" or {column, unit, sign}");
      ChannelMapEntry e;
      e.channel = out;
      for (const auto& f : v) {
        if (!f.first.IsScalar()) throw InputError(where, line, out, "a key must be column, unit or sign");
        const std::string key = f.first.Scalar();
        const std::string val = yaml_scalar(f.second, out + "." + key, where);
        if (key == "column") {
          e.column = val;
        } else if (key == "unit") {
          e.unit = unit_from_string(trim(val));
          if (!e.unit)
            throw InputError(where, line, out + ".unit",
                             "unknown unit '" + val + "' (units: " + accepted_unit_suffixes() + ")");
        } else if (key == "sign") {
          const double s = parse_double(val, where, line, out + ".sign");
          if (s != 1.0 && s != -1.0) throw InputError(where, line, out + ".sign", "must be 1 or -1, got " + val);
          e.sign = s;
        } else {
          throw InputError(where, line, out + "." + key, "unknown key (keys: column, unit, sign)");
        }
      }
      add_entry(m, std::move(e), where);
    } catch (const InputError& err) {
      if (err.line() != 0) throw;
      throw InputError(where, line, err.field(), err.message());
    }
  }
  if (m.entries.empty()) throw InputError(where, 0, "channel_map", "empty mapping");
  return m;
}

ResolvedChannelMap resolve_channel_map(const ChannelMap& map, const std::vector<std::string>& columns,
                                       const std::string& file, std::size_t header_line) {
  ResolvedChannelMap r;
  for (const auto& e : map.entries) {
    const auto it = std::find(columns.begin(), columns.end(), e.column);
    if (it == columns.end()) {
      std::string have;
      for (const auto& c : columns) have += (have.empty() ? "'" : ", '") + c + "'";
      throw InputError(file, header_line, e.channel, "no column '" + e.column + "' (columns: " + have + ")");
    }
    std::optional<Unit> unit = e.unit ? e.unit : unit_from_channel_name(e.column);
    if (!unit)
      throw InputError(file, header_line, e.channel,
                       "no unit for column '" + e.column + "': write " + e.channel + "=" + e.column + ":UNIT");
    check_unit(e.channel, *unit, file, header_line);
    MappedChannel mc;
    mc.column = static_cast<std::size_t>(it - columns.begin());
    mc.sign = e.sign;
    const std::string_view suffix = unit_suffix(*unit);
    mc.info = ChannelInfo{e.channel + (suffix.empty() ? "" : "_" + std::string(suffix)), *unit};
    if (e.channel == "t")
      r.time = mc;
    else
      r.channels.push_back(mc);
  }
  if (r.channels.empty()) throw InputError(file, header_line, "channel_map", "the mapping names no channel besides t");
  return r;
}

}  // namespace memsnav::io
