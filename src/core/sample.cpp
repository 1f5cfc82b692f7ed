#include "memsnav/core/sample.hpp"

#include <array>
#include <utility>

namespace memsnav {

namespace {
constexpr std::array<std::pair<Unit, std::string_view>, 12> kSuffixes{{
    {Unit::counts, "counts"},
    {Unit::V, "V"},
    {Unit::mV, "mV"},
    {Unit::g, "g"},
    {Unit::mps2, "mps2"},
    {Unit::dps, "dps"},
    {Unit::radps, "radps"},
    {Unit::degC, "degC"},
    {Unit::K, "K"},
    {Unit::deg, "deg"},
    {Unit::rad, "rad"},
    {Unit::m, "m"},
}};
}  // namespace

std::string_view unit_suffix(Unit u) {
  for (const auto& [unit, suffix] : kSuffixes)
    if (unit == u) return suffix;
  return "";
}

std::optional<Unit> unit_from_channel_name(std::string_view name) {
  const auto pos = name.rfind('_');
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string_view suffix = name.substr(pos + 1);
  for (const auto& [unit, s] : kSuffixes)
    if (s == suffix) return unit;
  return std::nullopt;
}

std::optional<std::size_t> Layout::find(std::string_view name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name) return i;
  return std::nullopt;
}

}  // namespace memsnav
