// ProfileLoader: finds, reads and layers YAML profiles into Settings.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "profiles/settings.hpp"

namespace YAML {
class Node;
}

namespace zipfab::profiles {

struct ProfileChoice {
  std::string printer;   // name under profiles/printers/ or a path to a YAML file; empty: defaults
  std::string material;  // name under profiles/materials/ or a path; empty: the defaults
  std::string mesh;      // empty: no mesh, the part is printed plain
  std::vector<std::string> overrides;  // "key=value", as given to --set
};

class ProfileLoader {
 public:
  // Uses $ZIPFAB_PROFILE_DIR, then the source tree's profiles/, then the installed share dir.
  ProfileLoader();
  explicit ProfileLoader(std::filesystem::path profile_dir)
      : profile_dir_(std::move(profile_dir)) {}

  // Layers defaults < printer < material < mesh < overrides.
  Settings load(const ProfileChoice& choice) const;

  // Applies one YAML file's keys (of `group`, or slicing keys) onto settings. `inherits: NAME`
  // (a profile beside the file, else a shipped one of the same kind) or `inherits: FILE`
  // (relative to this file) applies that profile first; a loop is an error naming the chain.
  static void apply_file(Settings& settings, const std::filesystem::path& file, SettingGroup group);
  // Applies "key=value" overrides.
  static void apply_overrides(Settings& settings, const std::vector<std::string>& overrides);

  // NAME -> profile_dir/<kind>/NAME.yaml; a path that exists is taken as it is.
  std::filesystem::path resolve(std::string_view kind, const std::string& name_or_file) const;
  std::vector<std::string> available(std::string_view kind) const;
  const std::filesystem::path& profile_dir() const { return profile_dir_; }

 private:
  static void apply_file(Settings& settings, const std::filesystem::path& file, SettingGroup group,
                         std::vector<std::filesystem::path>& chain);
  static void apply_root(Settings& settings, const std::filesystem::path& file,
                         const YAML::Node& root, SettingGroup group,
                         std::vector<std::filesystem::path>& chain);

  std::filesystem::path profile_dir_;
};

}  // namespace zipfab::profiles
