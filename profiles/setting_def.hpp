// SettingDef: the one declaration of a setting (name, type, unit, default, range, help).
#pragma once

#include <string_view>
#include <vector>

namespace zipfab::profiles {

enum class SettingType { integer, real, boolean, string, choice, text, rules };

// Which profile file may set a key; `slicing` keys may be set anywhere. `sheet` keys (the sheet
// stock and the cutter of cut sheets) have no profile file yet: a design's `set:` or --set.
enum class SettingGroup { printer, material, mesh, slicing, sheet };

struct SettingDef {
  std::string_view name;
  SettingType type;
  SettingGroup group;
  std::string_view unit;           // "mm", "mm/s", "°C", "%", "" ...
  std::string_view default_value;  // YAML text, parsed like a value from a file
  double min = 0;                  // inclusive range for integer and real
  double max = 0;
  std::vector<std::string_view> choices;  // for SettingType::choice
  std::string_view help;
};

std::string_view to_string(SettingType type);
std::string_view to_string(SettingGroup group);

}  // namespace zipfab::profiles
