#pragma once
// Where memsnav's bundled data lives (profiles/, scenarios/, data/ with sample-run.csv and
// report-2007/). One rule for an installed tool and for a build tree, so no source path is compiled
// in: $MEMSNAV_DATA_DIR when set and non-empty, else <folder of the running executable>/<rel>, where
// <rel> is the install layout's path from the binary folder to the data folder ("../share/memsnav" for
// the GNU layout). A build tree mirrors that layout: CMake makes <build>/share/memsnav with links to the
// source folders, so bin/memsnav and the test executables in tests/ find it the same way.
#include <filesystem>
#include <string>

namespace memsnav::io {

/// The data folder (absolute or as given in $MEMSNAV_DATA_DIR). Throws InputError naming every place
/// looked at, and how to override, when that folder does not exist.
std::filesystem::path data_dir();

/// data_dir() / relative, e.g. data_path("profiles"), data_path("data/sample-run.csv"). The entry
/// itself is not checked (callers report a missing file with their own context).
std::filesystem::path data_path(const std::filesystem::path& relative);

/// The running executable's path (/proc/self/exe); empty when the system cannot tell.
std::filesystem::path executable_path();

}  // namespace memsnav::io
