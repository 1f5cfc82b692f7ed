#include "memsnav/core/sample.hpp"

#include <array>
#include <utility>

#include "memsnav/core/units.hpp"

namespace memsnav {

namespace {

// The unit table: one row per unit, the single source of suffixes, labels and SI factors.
constexpr double kG = units::kStandardGravity;
constexpr double kDeg = units::kPi / 180.0;
constexpr std::array<UnitInfo, 24> kUnits{{
    {Unit::counts, Quantity::counts, "counts", "counts", Unit::counts, "counts", 1.0, 0.0, false},
    {Unit::V, Quantity::voltage, "V", "V", Unit::V, "V", 1.0, 0.0, false},
    {Unit::mV, Quantity::voltage, "mV", "mV", Unit::V, "V", 1e-3, 0.0, false},
    {Unit::g, Quantity::acceleration, "g", "g", Unit::mps2, "m/s^2", kG, 0.0, true},
    {Unit::mps2, Quantity::acceleration, "mps2", "m/s^2", Unit::mps2, "m/s^2", 1.0, 0.0, true},
    {Unit::dps, Quantity::angular_rate, "dps", "deg/s", Unit::radps, "rad/s", kDeg, 0.0, true},
    {Unit::radps, Quantity::angular_rate, "radps", "rad/s", Unit::radps, "rad/s", 1.0, 0.0, true},
    {Unit::degC, Quantity::temperature, "degC", "degC", Unit::K, "K", 1.0, 273.15, true},
    {Unit::K, Quantity::temperature, "K", "K", Unit::K, "K", 1.0, 0.0, true},
    {Unit::deg, Quantity::angle, "deg", "deg", Unit::rad, "rad", kDeg, 0.0, true},
    {Unit::rad, Quantity::angle, "rad", "rad", Unit::rad, "rad", 1.0, 0.0, true},
    {Unit::m, Quantity::length, "m", "m", Unit::m, "m", 1.0, 0.0, true},
    {Unit::unitless, Quantity::unknown, "", "units", Unit::unitless, "units", 1.0, 0.0, false},
    {Unit::mg, Quantity::acceleration, "mg", "mg", Unit::mps2, "m/s^2", 1e-3 * kG, 0.0, true},
    {Unit::ug, Quantity::acceleration, "ug", "ug", Unit::mps2, "m/s^2", 1e-6 * kG, 0.0, true},
    {Unit::uT, Quantity::magnetic_field, "uT", "uT", Unit::T, "T", 1e-6, 0.0, true},
    {Unit::gauss, Quantity::magnetic_field, "gauss", "gauss", Unit::T, "T", 1e-4, 0.0, true},
    {Unit::s, Quantity::time, "s", "s", Unit::s, "s", 1.0, 0.0, true},
    {Unit::ms, Quantity::time, "ms", "ms", Unit::s, "s", 1e-3, 0.0, true},
    {Unit::us, Quantity::time, "us", "us", Unit::s, "s", 1e-6, 0.0, true},
    {Unit::ns, Quantity::time, "ns", "ns", Unit::s, "s", 1e-9, 0.0, true},
    {Unit::Pa, Quantity::pressure, "Pa", "Pa", Unit::Pa, "Pa", 1.0, 0.0, true},
    {Unit::hPa, Quantity::pressure, "hPa", "hPa", Unit::Pa, "Pa", 100.0, 0.0, true},
    {Unit::T, Quantity::magnetic_field, "T", "T", Unit::T, "T", 1.0, 0.0, true},
}};

// Other spellings accepted in names (after '_') and in unit strings, besides the canonical suffixes.
struct Alias {
  std::string_view text;
  Unit unit;
};
// In channel names, after the last '_' (or, for two-token aliases, the last two).
// "G" is not taken for gauss: next to "g" it is too easily a typo.
constexpr std::array<Alias, 4> kNameAliases{{
    {"C", Unit::degC},
    {"rad_s", Unit::radps},
    {"deg_s", Unit::dps},
    {"m_s2", Unit::mps2},
}};
// In free unit strings ("gyro_x=deg/s", "(deg/s)").
constexpr std::array<Alias, 15> kLabelAliases{{
    {"deg/s", Unit::dps},    {"°/s", Unit::dps},      {"rad/s", Unit::radps}, {"m/s^2", Unit::mps2},
    {"m/s2", Unit::mps2},    {"m/s²", Unit::mps2},    {"C", Unit::degC},      {"°C", Unit::degC},
    {"rad_s", Unit::radps},  {"deg_s", Unit::dps},    {"µT", Unit::uT},       {"mbar", Unit::hPa},
    {"sec", Unit::s},        {"count", Unit::counts}, {"Gauss", Unit::gauss},
}};

std::optional<Unit> from_suffix(std::string_view s) {
  if (s.empty()) return std::nullopt;
  for (const auto& u : kUnits)
    if (!u.suffix.empty() && u.suffix == s) return u.unit;
  return std::nullopt;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

}  // namespace

UnitInfo unit_info(Unit u) {
  UnitInfo r = kUnits[12];  // unitless
  for (const auto& i : kUnits)
    if (i.unit == u) r = i;
  // Plausible limits per quantity, in SI, then in the unit's own values.
  switch (r.quantity) {
    case Quantity::angular_rate: r.max_abs = 1e5 / r.si_factor; break;
    case Quantity::acceleration: r.max_abs = 1e6 / r.si_factor; break;
    case Quantity::voltage: r.max_abs = 1e4 / r.si_factor; break;
    case Quantity::counts: r.max_abs = 4294967296.0; break;
    default: break;
  }
  return r;
}

std::string_view unit_suffix(Unit u) { return unit_info(u).suffix; }

std::string_view quantity_name(Quantity q) {
  switch (q) {
    case Quantity::acceleration: return "acceleration";
    case Quantity::angular_rate: return "angular_rate";
    case Quantity::magnetic_field: return "magnetic_field";
    case Quantity::temperature: return "temperature";
    case Quantity::voltage: return "voltage";
    case Quantity::angle: return "angle";
    case Quantity::length: return "length";
    case Quantity::time: return "time";
    case Quantity::pressure: return "pressure";
    case Quantity::counts: return "counts";
    case Quantity::unknown: break;
  }
  return "unknown";
}

std::optional<Unit> unit_from_string(std::string_view unit) {
  while (!unit.empty() && (unit.front() == ' ' || unit.front() == '\t')) unit.remove_prefix(1);
  while (!unit.empty() && (unit.back() == ' ' || unit.back() == '\t')) unit.remove_suffix(1);
  if (auto u = from_suffix(unit)) return u;
  for (const auto& u : kUnits)
    if (u.label == unit && u.unit != Unit::unitless) return u.unit;
  for (const auto& a : kLabelAliases)
    if (a.text == unit) return a.unit;
  return std::nullopt;
}

std::optional<Unit> unit_from_channel_name(std::string_view name) {
  // "Gyroscope X (deg/s)": a unit in parentheses at the end.
  if (!name.empty() && name.back() == ')') {
    const auto open = name.rfind('(');
    if (open != std::string_view::npos) return unit_from_string(name.substr(open + 1, name.size() - open - 2));
    return std::nullopt;
  }
  const auto pos = name.rfind('_');
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string_view last = name.substr(pos + 1);
  // Two-token spellings first ("gyro_x_rad_s": "s" alone would read as seconds).
  if (pos > 0) {
    const auto pos2 = name.rfind('_', pos - 1);
    if (pos2 != std::string_view::npos) {
      const std::string_view two = name.substr(pos2 + 1);
      for (const auto& a : kNameAliases)
        if (a.text.find('_') != std::string_view::npos && a.text == two) return a.unit;
    }
  }
  if (auto u = from_suffix(last)) return u;
  for (const auto& a : kNameAliases)
    if (a.text.find('_') == std::string_view::npos && a.text == last) return a.unit;
  return std::nullopt;
}

std::string accepted_unit_suffixes() {
  std::string s;
  for (const auto& u : kUnits)
    if (!u.suffix.empty()) s += (s.empty() ? "" : " ") + std::string(u.suffix);
  s += " (also C, rad_s, deg_s, m_s2, or a unit in parentheses: \"(deg/s)\")";
  return s;
}

Quantity channel_quantity(std::string_view name, Unit unit) {
  const UnitInfo info = unit_info(unit);
  if (info.physical) return info.quantity;
  const std::string n = lower(name);
  if (n.find("temp") != std::string::npos) return Quantity::temperature;
  if (starts_with(n, "acc")) return Quantity::acceleration;
  if (starts_with(n, "gyr")) return Quantity::angular_rate;
  if (starts_with(n, "mag")) return Quantity::magnetic_field;
  if (unit == Unit::V || unit == Unit::mV) return Quantity::voltage;
  if (unit == Unit::counts) return Quantity::counts;
  return Quantity::unknown;
}

std::optional<std::size_t> Layout::find(std::string_view name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name) return i;
  return std::nullopt;
}

}  // namespace memsnav
