#pragma once
// The web page's files (web/), embedded into the binary at build time by cmake/embed_web.cmake, so the
// server needs no files at run time and the browser fetches nothing from elsewhere.
#include <cstddef>
#include <string_view>

namespace memsnav::app::detail {

struct WebAsset {
  std::string_view path;          ///< URL path, "/" for index.html
  std::string_view content_type;
  std::string_view body;
};

/// The asset at a URL path, nullptr when none.
const WebAsset* find_web_asset(std::string_view path);

}  // namespace memsnav::app::detail
