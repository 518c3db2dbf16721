// AtomicOutput: the one way zipfab writes output files: each appears whole, under its own name,
// or not at all; a set of them (a plate's G-code and manifest, a design's whole directory)
// appears together at commit().
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

namespace zipfab {

// Each file is written under its own name into a hidden directory inside the output directory
// (`.zipfab-tmp-PID-N/NAME`: the same file system, and a writer that records a file's name sees
// the final one), by stream (open) or by path for writers that take one (path). commit()
// flushes them to disk, renames them into place and syncs the directory. Destroyed without
// commit(), it removes the temporaries (and the directory, if it created it and left it empty), so
// an error or a cancel leaves nothing half-written and nothing of this run.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path directory);  // created if it does not exist
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // A stream for `name` inside the directory; valid until commit() or destruction.
  std::ofstream& open(const std::string& name);
  // Where to write `name` now, for a writer that opens the file itself (a path it then does
  // not write is no file at commit).
  std::filesystem::path path(const std::string& name);
  void write_text(const std::string& name, const std::string& text);

  // Files of an earlier run into the same directory that this run replaces: those it does not
  // write again are removed at commit (a cut sheet that is no longer made must not be cut).
  // Only plain names inside the directory; by name, or every name `pattern` matches whole.
  void supersedes(std::vector<std::string> names);
  void supersedes_matching(const std::regex& pattern);

  void commit();
  const std::filesystem::path& directory() const { return directory_; }

 private:
  struct Entry {
    std::string name;
    std::filesystem::path final_path;
    std::filesystem::path temp_path;
    std::unique_ptr<std::ofstream> stream;  // none: written by path
  };
  Entry& add(const std::string& name);
  bool written(const std::string& name) const;
  void remove_superseded();

  std::filesystem::path directory_;
  std::filesystem::path temp_dir_;  // created with the first file
  bool created_directory_ = false;
  bool committed_ = false;
  std::vector<std::unique_ptr<Entry>> entries_;
  std::vector<std::string> superseded_;
  std::vector<std::regex> superseded_patterns_;
};

}  // namespace zipfab
