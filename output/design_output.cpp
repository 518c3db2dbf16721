#include "output/design_output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <stdexcept>

namespace zipfab::output {

namespace fs = std::filesystem;

DesignOutput::DesignOutput(fs::path directory) : directory_(std::move(directory)) {
  if (directory_.empty()) directory_ = ".";
  const fs::path absolute = fs::absolute(directory_).lexically_normal();
  fs::path parent = absolute.parent_path();
  std::string leaf = absolute.filename().string();
  if (leaf.empty()) {  // "out/" -> "out"
    leaf = parent.filename().string();
    parent = parent.parent_path();
  }
  std::error_code error;
  fs::create_directories(parent, error);
  temp_ = parent / fmt::format(".{}.tmp-{}", leaf, static_cast<long>(::getpid()));
  fs::remove_all(temp_, error);
  if (!fs::create_directory(temp_, error))
    throw std::runtime_error(fmt::format("{}: cannot create the output directory beside it: {}",
                                         directory_.string(), error.message()));
}

DesignOutput::~DesignOutput() {
  if (!committed_) {
    std::error_code error;
    fs::remove_all(temp_, error);
  }
}

fs::path DesignOutput::path(const std::string& name) {
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);
  return temp_ / name;
}

void DesignOutput::write_text(const std::string& name, const std::string& text) {
  const fs::path file = path(name);
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(fmt::format("{}: cannot write", (directory_ / name).string()));
}

void DesignOutput::supersedes(std::vector<std::string> names) {
  for (auto& name : names)
    // Only plain names inside the directory: never a path out of it.
    if (!name.empty() && name.find('/') == std::string::npos && name != "." && name != "..")
      superseded_.push_back(std::move(name));
}

void DesignOutput::commit() {
  std::error_code error;
  if (!fs::exists(directory_)) {
    fs::rename(temp_, directory_, error);
    if (error)
      throw std::runtime_error(fmt::format("{}: cannot move the output into place: {}",
                                           directory_.string(), error.message()));
    committed_ = true;
    return;
  }
  if (!fs::is_directory(directory_))
    throw std::runtime_error(fmt::format("{}: exists and is not a directory", directory_.string()));
  static const std::regex plate_file(R"(plate-\d+\.(stl|gcode|manifest\.json))");
  const auto written = [&](const std::string& name) {
    return std::find(names_.begin(), names_.end(), name) != names_.end();
  };
  for (const auto& item : fs::directory_iterator(directory_, error)) {
    const std::string name = item.path().filename().string();
    const bool superseded =
        std::find(superseded_.begin(), superseded_.end(), name) != superseded_.end();
    if ((std::regex_match(name, plate_file) || superseded) && !written(name))
      fs::remove(item.path(), error);
  }
  for (const auto& name : names_) {
    fs::rename(temp_ / name, directory_ / name, error);
    if (error)
      throw std::runtime_error(fmt::format("{}: cannot move into place: {}",
                                           (directory_ / name).string(), error.message()));
  }
  fs::remove_all(temp_, error);
  committed_ = true;
}

}  // namespace zipfab::output
