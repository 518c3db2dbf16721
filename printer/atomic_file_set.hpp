// AtomicFileSet: output files that appear together, complete, or not at all.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace zipfab::printer {

// Each file is written to a hidden temporary beside its final name; commit() flushes them to
// disk and renames them into place. Destroyed without commit(), it removes the temporaries
// (and the output directory, if it created it and left it empty), so an error leaves nothing
// half-written.
class AtomicFileSet {
 public:
  explicit AtomicFileSet(std::filesystem::path directory);
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // A stream for `name` inside the directory; valid until commit() or destruction.
  std::ofstream& open(const std::string& name);
  void commit();

  const std::filesystem::path& directory() const { return directory_; }

 private:
  struct Entry {
    std::filesystem::path final_path;
    std::filesystem::path temp_path;
    std::ofstream stream;
  };
  std::filesystem::path directory_;
  bool created_directory_ = false;
  bool committed_ = false;
  std::vector<std::unique_ptr<Entry>> entries_;
};

}  // namespace zipfab::printer
