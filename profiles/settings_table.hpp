// The settings table: every option zipfab has, declared once.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "profiles/setting_def.hpp"

namespace zipfab::profiles {

const std::vector<SettingDef>& settings_table();
const SettingDef* find_setting(std::string_view name);

// The table as Markdown (docs/profiles.md) and as a terminal listing (`zipfab settings`).
std::string settings_table_markdown();
std::string settings_table_text();

}  // namespace zipfab::profiles
