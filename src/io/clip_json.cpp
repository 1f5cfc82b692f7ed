#include "memsnav/io/clip_json.hpp"

#include "memsnav/core/time.hpp"

namespace memsnav::io {

nlohmann::json clip_json(const ClipSummary& c) {
  nlohmann::json j;
  j["samples"] = c.samples;
  j["of"] = c.total;
  nlohmann::json per = nlohmann::json::object();
  for (std::size_t k = 0; k < c.channels.size(); ++k)
    if (c.per_channel[k] > 0) per[c.channels[k]] = c.per_channel[k];
  j["per_channel"] = per;
  nlohmann::json first = nlohmann::json::array();
  for (std::size_t k = 0; k < c.first_index.size(); ++k)
    first.push_back({{"index", c.first_index[k]}, {"t_s", ns_to_seconds(c.first_t_ns[k])}});
  j["first"] = first;
  return j;
}

}  // namespace memsnav::io
