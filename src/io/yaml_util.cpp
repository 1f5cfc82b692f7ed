#include "yaml_util.hpp"

#include <fstream>
#include <sstream>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

std::string read_text_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace memsnav::io
