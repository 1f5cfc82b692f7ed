#include "memsnav/core/clipping.hpp"

#include <cstdio>

#include "memsnav/core/time.hpp"

namespace memsnav {

ClipCounter::ClipCounter(const Layout& layout) {
  for (const auto& c : layout.channels) summary_.channels.push_back(c.name);
  summary_.per_channel.assign(summary_.channels.size(), 0);
}

void ClipCounter::add(const Frame& f, std::size_t index) {
  ++summary_.total;
  if (f.saturated == 0) return;
  ++summary_.samples;
  for (std::size_t c = 0; c < summary_.per_channel.size(); ++c)
    if (f.is_saturated(c)) ++summary_.per_channel[c];
  if (summary_.first_index.size() < ClipSummary::kListed) {
    summary_.first_index.push_back(index);
    summary_.first_t_ns.push_back(f.t_ns);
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
