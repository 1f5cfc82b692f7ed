#include "memsnav/core/clipping.hpp"

#include <cstdio>
#include <utility>

#include "memsnav/core/time.hpp"

namespace memsnav {

ClipCounter::ClipCounter(const Layout& layout) {
  for (const auto& c : layout.channels) summary_.channels.push_back(c.name);
  summary_.per_channel.assign(summary_.channels.size(), 0);
}

ClipCounter::ClipCounter(std::vector<std::string> channels) {
  summary_.channels = std::move(channels);
  summary_.per_channel.assign(summary_.channels.size(), 0);
}

void ClipCounter::add(const Frame& f, std::size_t index) { add_mask(f.saturated, f.t_ns, index); }

void ClipCounter::add_mask(std::uint32_t saturated, std::int64_t t_ns, std::size_t index) {
  ++summary_.total;
  if (saturated == 0) return;
  ++summary_.samples;
  for (std::size_t c = 0; c < summary_.per_channel.size() && c < 32; ++c)
    if ((saturated >> c) & 1U) ++summary_.per_channel[c];
  if (summary_.first_index.size() < ClipSummary::kListed) {
    summary_.first_index.push_back(index);
    summary_.first_t_ns.push_back(t_ns);
  }
}

std::string ClipSummary::describe() const {
  if (samples == 0) return {};
  std::string s = std::to_string(samples) + " of " + std::to_string(total) + " samples clipped (";
  bool first = true;
  for (std::size_t c = 0; c < per_channel.size(); ++c) {
    if (per_channel[c] == 0) continue;
    s += (first ? "" : ", ") + channels[c] + " " + std::to_string(per_channel[c]);
    first = false;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "), first at t = %.6g s (sample %zu, counting from 1)", ns_to_seconds(first_t_ns.front()),
                first_index.front() + 1);
  return s + buf;
}

}  // namespace memsnav
