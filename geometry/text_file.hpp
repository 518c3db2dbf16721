// read_text_file: a whole file's bytes, for the readers that parse a file at once (a design, an
// OFF or PLY mesh); nothing when it cannot be opened, so that each names its own error.
#pragma once

#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace zipfab::geometry {

inline std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace zipfab::geometry
