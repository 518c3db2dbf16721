#include "profiles/profile_loader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>

#include "core/closest_name.hpp"
#include "core/excerpt.hpp"
#include "profiles/settings_table.hpp"

namespace zipfab::profiles {

namespace fs = std::filesystem;

namespace {

std::string suggestion(std::string_view key) {
  std::vector<std::string_view> names;
  for (const auto& def : settings_table()) names.push_back(def.name);
  const std::string best = closest_name(key, names);
  return best.empty() ? "" : fmt::format(" (did you mean `{}`?)", best);
}

std::string kind_folder(std::string_view kind) {
  return kind == "mesh" ? "meshes" : std::string(kind) + "s";
}

}  // namespace

ProfileLoader::ProfileLoader() {
  if (const char* env = std::getenv("ZIPFAB_PROFILE_DIR"); env != nullptr && *env != 0) {
    profile_dir_ = env;
  } else if (fs::exists(fs::path(ZIPFAB_SOURCE_PROFILE_DIR) / "printers")) {
    profile_dir_ = ZIPFAB_SOURCE_PROFILE_DIR;
  } else {
    profile_dir_ = ZIPFAB_INSTALLED_PROFILE_DIR;
  }
}

namespace {

std::string group_folder(SettingGroup group) {
  return group == SettingGroup::mesh ? "meshes" : std::string(to_string(group)) + "s";
}

YAML::Node read_profile(const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(name);
  } catch (const YAML::BadFile&) {
    throw SettingsError(fmt::format("{}: cannot read the file", name));
  } catch (const YAML::Exception& error) {
    throw SettingsError(
        fmt::format("{}:{}: not valid YAML: {}", name, error.mark.line + 1, error.msg));
  }
  if (!root.IsNull() && !root.IsMap())
    throw SettingsError(fmt::format("{}:{}: a profile must be a mapping of `key: value`", name,
                                    root.Mark().line + 1));
  return root;
}

// The file `inherits: <value>` names: a path (relative to the inheriting file), a profile beside
// it, or a shipped profile of the same kind.
fs::path parent_of(const fs::path& file, const YAML::Node& value, const std::string& where,
                   SettingGroup group) {
  if (!value.IsScalar() || value.Scalar().empty())
    throw SettingsError(
        fmt::format("{}: inherits: expected the name or file of one profile", where));
  const std::string& text = value.Scalar();
  const bool path = text.find('/') != std::string::npos || text.ends_with(".yaml");
  const fs::path beside = file.parent_path() / (path ? text : text + ".yaml");
  if (fs::is_regular_file(beside)) return beside;
  if (!path) {
    const ProfileLoader shipped;
    const fs::path in_dir = shipped.profile_dir() / group_folder(group) / (text + ".yaml");
    if (fs::is_regular_file(in_dir)) return in_dir;
  }
  throw SettingsError(
      fmt::format("{}: inherits: no profile `{}` beside this file or among the "
                  "shipped {}",
                  where, excerpt(text), group_folder(group)));
}

}  // namespace

void ProfileLoader::apply_file(Settings& settings, const fs::path& file, SettingGroup group) {
  std::vector<fs::path> chain;
  apply_file(settings, file, group, chain);
}

void ProfileLoader::apply_file(Settings& settings, const fs::path& file, SettingGroup group,
                               std::vector<fs::path>& chain) {
  const std::string name = file.string();
  std::error_code error;
  const fs::path canonical = fs::weakly_canonical(file, error);
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end() || chain.size() >= 16) {
    std::string names;
    for (const auto& link : chain) names += link.filename().string() + " → ";
    throw SettingsError(
        fmt::format("{}: inherits: a loop ({}{})", name, names, file.filename().string()));
  }
  chain.push_back(canonical);
  const YAML::Node root = read_profile(name);
  if (!root.IsNull()) apply_root(settings, file, root, group, chain);  // empty: changes nothing
  chain.pop_back();
}

void ProfileLoader::apply_root(Settings& settings, const fs::path& file, const YAML::Node& root,
                               SettingGroup group, std::vector<fs::path>& chain) {
  const std::string name = file.string();
  // The parent first, whatever line `inherits` is on: this file's keys override it.
  for (const auto& item : root)
    if (item.first.IsScalar() && item.first.Scalar() == "inherits")
      apply_file(settings,
                 parent_of(file, item.second,
                           fmt::format("{}:{}", name, item.first.Mark().line + 1), group),
                 group, chain);
  for (const auto& item : root) {
    const std::string where = fmt::format("{}:{}", name, item.first.Mark().line + 1);
    // A YAML key may be a list or a mapping ("? [a, b]: 1"); a setting's name is plain text.
    if (!item.first.IsScalar())
      throw SettingsError(
          fmt::format("{}: a key must be a setting's name, not a list or a map", where));
    const std::string& key = item.first.Scalar();
    if (key == "inherits") continue;
    const SettingDef* def = find_setting(key);
    if (def == nullptr)
      throw SettingsError(
          fmt::format("{}: unknown key `{}`{}", where, excerpt(key), suggestion(key)));
    if (def->group != group && def->group != SettingGroup::slicing)
      throw SettingsError(
          fmt::format("{}: `{}` is a {} setting; it does not belong in a {} profile", where, key,
                      to_string(def->group), to_string(group)));
    try {
      settings.set_from_node(key, item.second, where);
    } catch (const YAML::Exception& yaml_error) {
      // The value's own checks name what they expect; this is the net under them.
      throw SettingsError(fmt::format("{}: `{}`: {}", where, key, yaml_error.msg));
    }
  }
}

void ProfileLoader::apply_overrides(Settings& settings, const std::vector<std::string>& overrides) {
  for (const auto& item : overrides) {
    auto equals = item.find('=');
    if (equals == std::string::npos || equals == 0)
      throw SettingsError(fmt::format("--set {}: expected key=value", item));
    auto key = item.substr(0, equals);
    if (find_setting(key) == nullptr)
      throw SettingsError(fmt::format("--set {}: unknown key `{}`{}", item, key, suggestion(key)));
    settings.set_from_text(key, item.substr(equals + 1), "--set " + key);
  }
}

fs::path ProfileLoader::resolve(std::string_view kind, const std::string& name_or_file) const {
  const bool looks_like_path = name_or_file.find('/') != std::string::npos ||
                               name_or_file.ends_with(".yaml") || name_or_file.ends_with(".yml");
  if (looks_like_path || fs::is_regular_file(name_or_file)) {
    if (!fs::is_regular_file(name_or_file))
      throw SettingsError(fmt::format("{} profile file `{}` not found", kind, name_or_file));
    return name_or_file;
  }
  auto path = profile_dir_ / kind_folder(kind) / (name_or_file + ".yaml");
  if (!fs::is_regular_file(path)) {
    std::string names;
    for (const auto& name : available(kind)) names += (names.empty() ? "" : ", ") + name;
    throw SettingsError(fmt::format("unknown {} profile `{}` (available: {})", kind, name_or_file,
                                    names.empty() ? "none in " + profile_dir_.string() : names));
  }
  return path;
}

std::vector<std::string> ProfileLoader::available(std::string_view kind) const {
  std::vector<std::string> names;
  std::error_code error;
  for (const auto& item : fs::directory_iterator(profile_dir_ / kind_folder(kind), error))
    if (item.path().extension() == ".yaml") names.push_back(item.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Settings ProfileLoader::load(const ProfileChoice& choice) const {
  Settings settings = Settings::defaults();
  if (!choice.printer.empty())
    apply_file(settings, resolve("printer", choice.printer), SettingGroup::printer);
  if (!choice.material.empty())
    apply_file(settings, resolve("material", choice.material), SettingGroup::material);
  if (!choice.mesh.empty()) {
    auto mesh_file = resolve("mesh", choice.mesh);
    settings.set("mesh_embed", true, mesh_file.string());
    apply_file(settings, mesh_file, SettingGroup::mesh);
  }
  apply_overrides(settings, choice.overrides);
  return settings;
}

}  // namespace zipfab::profiles
