#include "printer/atomic_file_set.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace zipfab::printer {

namespace fs = std::filesystem;

namespace {
void sync_path(const fs::path& path, bool directory) {
  int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}
}  // namespace

AtomicFileSet::AtomicFileSet(fs::path directory) : directory_(std::move(directory)) {
  std::error_code error;
  if (!fs::exists(directory_)) {
    if (!fs::create_directories(directory_, error) && error)
      throw std::runtime_error("cannot create the output directory " + directory_.string() + ": " +
                               error.message());
    created_directory_ = true;
  } else if (!fs::is_directory(directory_)) {
    throw std::runtime_error("the output path " + directory_.string() + " is not a directory");
  }
}

AtomicFileSet::~AtomicFileSet() {
  if (committed_) return;
  std::error_code error;
  for (auto& entry : entries_) {
    entry->stream.close();
    fs::remove(entry->temp_path, error);
  }
  if (created_directory_ && fs::is_empty(directory_, error)) fs::remove(directory_, error);
}

std::ofstream& AtomicFileSet::open(const std::string& name) {
  auto entry = std::make_unique<Entry>();
  entry->final_path = directory_ / name;
  // Renaming over a device or a pipe (an output named /dev/null) would replace it with a file.
  if (fs::exists(entry->final_path) && !fs::is_regular_file(entry->final_path))
    throw std::runtime_error(entry->final_path.string() +
                             " exists and is not a regular file; not replacing it");
  entry->temp_path = directory_ / ("." + name + ".tmp-" + std::to_string(::getpid()));
  entry->stream.open(entry->temp_path, std::ios::binary | std::ios::trunc);
  if (!entry->stream)
    throw std::runtime_error("cannot write " + entry->temp_path.string() + ": " +
                             std::strerror(errno));
  entries_.push_back(std::move(entry));
  return entries_.back()->stream;
}

void AtomicFileSet::commit() {
  for (auto& entry : entries_) {
    entry->stream.flush();
    if (!entry->stream)
      throw std::runtime_error("cannot write " + entry->final_path.string() + " (disk full?)");
    entry->stream.close();
    sync_path(entry->temp_path, false);
  }
  for (auto& entry : entries_) fs::rename(entry->temp_path, entry->final_path);
  sync_path(directory_, true);
  committed_ = true;
}

}  // namespace zipfab::printer
