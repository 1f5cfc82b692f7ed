#pragma once
// Shared by the YAML readers of io (profiles, scenarios, calibration files, navigator configs,
// experiment reports): the 1-based line a node starts on, for InputError; a whole file as text.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <string>

namespace memsnav::io {

/// 1-based line of `n` in its document; 0 when yaml-cpp does not know it (a node built in memory).
inline std::size_t line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? static_cast<std::size_t>(m.line) + 1 : 0;
}

/// The whole file as bytes; InputError(path, 0) when it cannot be opened.
std::string read_text_file(const std::filesystem::path& p);

}  // namespace memsnav::io
