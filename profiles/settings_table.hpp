// The settings table: every option zipfab has, declared once.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "profiles/setting_def.hpp"

namespace zipfab::profiles {

const std::vector<SettingDef>& settings_table();
const SettingDef* find_setting(std::string_view name);

// Where profiles/setting_keys.hpp and the table disagree (a key without a setting, a setting
// without a key, a key of the wrong type), one line each; empty when they agree.
std::vector<std::string> setting_key_mismatches();

// The table as Markdown (docs/profiles.md) and as a terminal listing (`zipfab settings`).
std::string settings_table_markdown();
std::string settings_table_text();

}  // namespace zipfab::profiles
