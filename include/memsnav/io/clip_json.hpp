#pragma once
// ClipSummary as JSON, the same object in every --json output that consumes samples:
// {"samples": N, "of": TOTAL, "per_channel": {"acc_x_counts": n, ...}, "first": [{"index": i, "t_s": t}, ...]}.
#include <nlohmann/json.hpp>

#include "memsnav/core/clipping.hpp"

namespace memsnav::io {

nlohmann::json clip_json(const ClipSummary& c);

}  // namespace memsnav::io
