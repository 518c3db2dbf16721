// xml_text: text made safe to stand between XML (SVG) tags: <, > and & as entities.
#pragma once

#include <string>

namespace zipfab::geometry {

inline std::string xml_text(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace zipfab::geometry
