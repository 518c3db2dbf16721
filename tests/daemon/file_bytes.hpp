// A file's bytes, read and written whole: what the journal tests compare and damage.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace zipfab::daemon::test {

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace zipfab::daemon::test
