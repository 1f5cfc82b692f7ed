#pragma once
// The figure of `memsnav navigate --plot` (gnuplot through io/plot.hpp): the path from above with its
// stance points and the reference, height against time, the stance detector against time, heading
// against time.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "memsnav/app/navigate.hpp"

namespace memsnav::app::detail {

/// Draw the figure into `out` (.png or .svg). reference_n: the reference already in the estimate's
/// frame (aligned), m; empty when none. Throws InputError naming `out` when gnuplot is missing or fails.
void write_navigate_plot(const std::filesystem::path& out, const NavigateResult& result, const NavTrack& track,
                         const std::string& reference_name, const std::vector<std::int64_t>& reference_t_ns,
                         const std::vector<Eigen::Vector3d>& reference_n);

}  // namespace memsnav::app::detail
