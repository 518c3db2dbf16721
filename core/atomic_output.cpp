#include "core/atomic_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace zipfab {

namespace fs = std::filesystem;

namespace {

void sync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

bool plain_name(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != "..";
}

}  // namespace

AtomicOutput::AtomicOutput(fs::path directory) : directory_(std::move(directory)) {
  if (directory_.empty()) directory_ = ".";
  std::error_code error;
  if (!fs::exists(directory_)) {
    if (!fs::create_directories(directory_, error) && error)
      throw std::runtime_error(fmt::format("cannot create the output directory {}: {}",
                                           directory_.string(), error.message()));
    created_directory_ = true;
  } else if (!fs::is_directory(directory_)) {
    throw std::runtime_error(
        fmt::format("the output path {} is not a directory", directory_.string()));
  }
}

AtomicOutput::~AtomicOutput() {
  if (committed_) return;
  std::error_code error;
  for (auto& entry : entries_)
    if (entry->stream) entry->stream->close();
  if (!temp_dir_.empty()) fs::remove_all(temp_dir_, error);
  if (created_directory_ && fs::is_empty(directory_, error)) fs::remove(directory_, error);
}

AtomicOutput::Entry& AtomicOutput::add(const std::string& name) {
  for (auto& entry : entries_)
    if (entry->name == name) return *entry;  // written again: the same temporary
  if (!plain_name(name))
    throw std::runtime_error(
        fmt::format("{}: not a file name inside {}", name, directory_.string()));
  auto entry = std::make_unique<Entry>();
  entry->name = name;
  entry->final_path = directory_ / name;
  // Renaming over a device or a pipe (an output named /dev/null) would replace it with a file.
  if (fs::exists(entry->final_path) && !fs::is_regular_file(entry->final_path))
    throw std::runtime_error(entry->final_path.string() +
                             " exists and is not a regular file; not replacing it");
  if (temp_dir_.empty()) {
    // Per process and per writer: two writers into one directory never share a temporary.
    static std::atomic<unsigned> writers{0};
    const fs::path temp =
        directory_ / fmt::format(".zipfab-tmp-{}-{}", static_cast<long>(::getpid()), ++writers);
    std::error_code error;
    fs::remove_all(temp, error);  // left by a killed process of the same number
    if (!fs::create_directory(temp, error))
      throw std::runtime_error(fmt::format("cannot write in {}: {}", directory_.string(),
                                           error ? error.message() : "exists"));
    temp_dir_ = temp;
  }
  entry->temp_path = temp_dir_ / name;
  entries_.push_back(std::move(entry));
  return *entries_.back();
}

std::ofstream& AtomicOutput::open(const std::string& name) {
  Entry& entry = add(name);
  entry.stream =
      std::make_unique<std::ofstream>(entry.temp_path, std::ios::binary | std::ios::trunc);
  if (!*entry.stream)
    throw std::runtime_error("cannot write " + entry.temp_path.string() + ": " +
                             std::strerror(errno));
  return *entry.stream;
}

fs::path AtomicOutput::path(const std::string& name) {
  return add(name).temp_path;
}

void AtomicOutput::write_text(const std::string& name, const std::string& text) {
  std::ofstream& out = open(name);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("{}: cannot write", (directory_ / name).string()));
}

void AtomicOutput::supersedes(std::vector<std::string> names) {
  for (auto& name : names)
    if (plain_name(name)) superseded_.push_back(std::move(name));
}

void AtomicOutput::supersedes_matching(const std::regex& pattern) {
  superseded_patterns_.push_back(pattern);
}

bool AtomicOutput::written(const std::string& name) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const auto& entry) { return entry->name == name; });
}

void AtomicOutput::remove_superseded() {
  std::error_code error;
  for (const auto& item : fs::directory_iterator(directory_, error)) {
    const std::string name = item.path().filename().string();
    if (written(name) || !item.is_regular_file(error)) continue;
    const bool by_name =
        std::find(superseded_.begin(), superseded_.end(), name) != superseded_.end();
    const bool by_pattern =
        std::any_of(superseded_patterns_.begin(), superseded_patterns_.end(),
                    [&](const std::regex& pattern) { return std::regex_match(name, pattern); });
    if (by_name || by_pattern) fs::remove(item.path(), error);
  }
}

void AtomicOutput::commit() {
  for (auto& entry : entries_) {
    if (entry->stream) {
      entry->stream->flush();
      if (!*entry->stream)
        throw std::runtime_error("cannot write " + entry->final_path.string() + " (disk full?)");
      entry->stream->close();
    }
    sync_path(entry->temp_path, false);
  }
  remove_superseded();
  for (auto& entry : entries_) {
    // A path asked for and then not written (the writer chose not to): nothing to move.
    if (!entry->stream && !fs::exists(entry->temp_path)) continue;
    std::error_code error;
    fs::rename(entry->temp_path, entry->final_path, error);
    if (error)
      throw std::runtime_error(fmt::format("{}: cannot move into place: {}",
                                           entry->final_path.string(), error.message()));
  }
  std::error_code error;
  if (!temp_dir_.empty()) fs::remove_all(temp_dir_, error);
  sync_path(directory_, true);
  committed_ = true;
}

}  // namespace zipfab
