// The web page's files (web/), built into zipfabd by cmake/embed_web.cmake: the page a daemon
// serves is always the one it was built with, whatever is installed beside it.
#pragma once

#include <string_view>
#include <vector>

namespace zipfab::daemon {

struct WebAsset {
  std::string_view path;  // "/index.html", "/app.js", ...
  std::string_view content_type;
  std::string_view body;
};

// Every file; defined in the generated web_assets.cpp.
const std::vector<WebAsset>& web_assets();

}  // namespace zipfab::daemon
