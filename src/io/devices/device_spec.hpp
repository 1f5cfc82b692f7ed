#pragma once
// Parsing of the "key=value,key=value" tails of the device specs (i2c:, iio:, gpio:). Private to the
// device sources.
#include <string>
#include <utility>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io::devices {

using Options = std::vector<std::pair<std::string, std::string>>;

/// Split "a=1,b=2" into pairs; InputError(where, 0, item, ...) for an item without '=' or an empty key.
/// Values may hold '+' separated lists (channels=a+b) or, for `list_keys`, the following bare items
/// (channels=a,b,c): an item without '=' continues the previous list key.
inline Options split_options(const std::string& text, const std::string& where,
                             const std::vector<std::string>& list_keys = {}) {
  Options out;
  std::size_t pos = 0;
  bool in_list = false;
  while (pos <= text.size() && !text.empty()) {
    const auto comma = text.find(',', pos);
    const std::string item(trim(std::string_view(text).substr(pos, comma == std::string::npos ? std::string::npos : comma - pos)));
    pos = comma == std::string::npos ? text.size() + 1 : comma + 1;
    if (item.empty()) throw InputError(where, 0, "", "empty item in the option list");
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      if (in_list) {
        out.back().second += "," + item;
        continue;
      }
      throw InputError(where, 0, item, "expected key=value");
    }
    const std::string key(trim(std::string_view(item).substr(0, eq)));
    if (key.empty()) throw InputError(where, 0, item, "empty key");
    out.emplace_back(key, std::string(trim(std::string_view(item).substr(eq + 1))));
    in_list = false;
    for (const auto& k : list_keys) in_list = in_list || k == key;
  }
  return out;
}

/// Split a list value at ',' and '+'.
inline std::vector<std::string> split_list(const std::string& v) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : v) {
    if (c == ',' || c == '+') {
      out.push_back(std::string(trim(cur)));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(std::string(trim(cur)));
  return out;
}

/// "0"/"1"/"true"/"false"/"yes"/"no"; InputError naming the key otherwise.
inline bool parse_bool(const std::string& v, const std::string& where, const std::string& key) {
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw InputError(where, 0, key, "expected 0 or 1, got '" + v + "'");
}

}  // namespace memsnav::io::devices
