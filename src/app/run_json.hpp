#pragma once
// The final position as run.json and the run store's "position"/"result" events write it (m, deg).
#include <nlohmann/json.hpp>

#include "memsnav/run/run_flow.hpp"

namespace memsnav::app {

inline nlohmann::json position_json(const run::Position& p) {
  return {{"x_m", p.x_m}, {"y_m", p.y_m}, {"heading_deg", p.heading_deg}, {"samples", p.samples}};
}

}  // namespace memsnav::app
