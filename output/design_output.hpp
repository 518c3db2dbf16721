// DesignOutput: a design's output directory written atomically: every file goes to a hidden
// temporary directory beside it, which commit() renames into place.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace zipfab::output {

class DesignOutput {
 public:
  explicit DesignOutput(std::filesystem::path directory);
  ~DesignOutput();  // without commit(): the temporary directory and its files are removed
  DesignOutput(const DesignOutput&) = delete;
  DesignOutput& operator=(const DesignOutput&) = delete;

  // Where to write `name` now (inside the temporary directory).
  std::filesystem::path path(const std::string& name);
  void write_text(const std::string& name, const std::string& text);

  // Files an earlier run wrote into the directory that this run replaces: those it does not
  // write again are removed at commit (a cut sheet that is no longer made must not be cut).
  void supersedes(std::vector<std::string> names);

  // A new directory: one rename of the whole temporary directory. An existing one: each file is
  // renamed into it (each appears whole), and plate files of an earlier run that this one did
  // not write, and the superseded ones, are removed.
  void commit();
  const std::filesystem::path& directory() const { return directory_; }

 private:
  std::filesystem::path directory_;
  std::filesystem::path temp_;
  std::vector<std::string> names_;
  std::vector<std::string> superseded_;
  bool committed_ = false;
};

}  // namespace zipfab::output
