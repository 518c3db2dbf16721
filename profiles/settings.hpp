// Settings: the effective value of every setting of the table, with where each value came from.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

#include "core/input_error.hpp"
#include "profiles/region_rules.hpp"
#include "profiles/setting_def.hpp"
#include "profiles/setting_keys.hpp"

namespace zipfab::profiles {

// A user-facing error in a settings source; the message names the file, line and key.
class SettingsError : public InputError {
 public:
  using InputError::InputError;
};

using SettingValue = std::variant<std::int64_t, double, bool, std::string, RegionRules>;

struct SettingEntry {
  const SettingDef* def = nullptr;
  SettingValue value;
  std::string origin;  // "default", "profiles/printers/prusa-mk4.yaml:12", "--set"
};

class Settings {
 public:
  // Every setting at its built-in default.
  static Settings defaults();

  // A setting's value by its typed key (profiles/setting_keys.hpp): `get(key::wall_count)`.
  std::int64_t get(SettingKey<std::int64_t> key) const { return get_int(key.name); }
  double get(SettingKey<double> key) const { return get_real(key.name); }
  bool get(SettingKey<bool> key) const { return get_bool(key.name); }
  const std::string& get(SettingKey<std::string> key) const { return get_string(key.name); }
  const RegionRules& get(SettingKey<RegionRules>) const { return region_rules(); }
  const RegionRules& region_rules() const;

  // Sets a value parsed from text (YAML scalar syntax) and range-checks it.
  // `where` names the source for error messages and is kept as the origin.
  void set_from_text(std::string_view key, std::string_view text, const std::string& where);
  void set(std::string_view key, SettingValue value, const std::string& origin);
  // Sets a value from a YAML node of a profile file; `where` is "file:line".
  void set_from_node(std::string_view key, const YAML::Node& node, const std::string& where);

  const SettingEntry& entry(std::string_view key) const;
  const std::map<std::string, SettingEntry, std::less<>>& entries() const { return entries_; }

  // Text form of a value, as it would be written in a YAML profile.
  static std::string value_text(const SettingEntry& entry);

  // Replaces {setting_name} in a G-code template with the setting's value; unknown
  // placeholders are an error naming `where`.
  std::string expand_template(std::string_view text, const std::string& where) const;

 private:
  // By name, for the typed get() above and the table's own code: nothing else reads a setting
  // by a string.
  std::int64_t get_int(std::string_view key) const;
  double get_real(std::string_view key) const;  // also reads integer settings
  bool get_bool(std::string_view key) const;
  const std::string& get_string(std::string_view key) const;  // string, choice and text

  std::map<std::string, SettingEntry, std::less<>> entries_;
};

}  // namespace zipfab::profiles
