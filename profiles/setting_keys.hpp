// The typed name of every setting of the table (profiles/settings_table.cpp), so that code reads
// `settings.get(profiles::key::wall_count)` and a misspelt key, or one read as the wrong type, is
// a compile error rather than a failure at run time. Settings::defaults() checks this list
// against the table (the same names, the same types), and a test does so too: a setting added to
// the table without its key here fails at once.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "profiles/region_rules.hpp"

namespace zipfab::profiles {

// A setting's name with the C++ type its value is read as.
template <class T>
struct SettingKey {
  std::string_view name;
};

// X(kind, name) for every setting, in the table's order; kind is integer (std::int64_t), real
// (double), boolean (bool), text (std::string: string, choice and text settings) or rules.
// clang-format off
#define ZIPFAB_SETTING_KEYS(X) \
  X(text, printer_name) \
  X(real, bed_width) \
  X(real, bed_depth) \
  X(real, max_height) \
  X(real, bed_margin) \
  X(real, nozzle_diameter) \
  X(real, filament_diameter) \
  X(text, gcode_flavour) \
  X(boolean, relative_e) \
  X(text, start_gcode) \
  X(text, end_gcode) \
  X(text, cancel_gcode) \
  X(real, park_x) \
  X(real, park_y) \
  X(real, pause_lift) \
  X(real, pause_retract_length) \
  X(text, pause_mode) \
  X(integer, serial_baud) \
  X(real, temperature_poll_s) \
  X(real, link_reply_latency_ms) \
  X(real, link_line_rate_percent) \
  X(boolean, arc_fitting) \
  X(integer, rx_buffer_bytes) \
  X(integer, command_buffer_lines) \
  X(integer, max_line_bytes) \
  X(integer, credit_clean_lines) \
  X(text, stray_command) \
  X(real, max_acceleration_mm_s2) \
  X(real, max_z_speed_mm_s) \
  X(real, idle_timeout_s) \
  X(boolean, idle_timeout_stops_motors) \
  X(text, pause_disarm_gcode) \
  X(text, pause_restore_gcode) \
  X(text, pause_keepalive_gcode) \
  X(text, pause_rehome_gcode) \
  X(text, material_name) \
  X(real, hotend_temperature_c) \
  X(real, first_layer_hotend_temperature_c) \
  X(real, standby_temperature_c) \
  X(real, bed_temperature_c) \
  X(real, first_layer_bed_temperature_c) \
  X(real, fan_speed_percent) \
  X(integer, fan_start_layer) \
  X(real, filament_density_g_cm3) \
  X(real, extrusion_multiplier) \
  X(real, min_layer_time_s) \
  X(real, min_print_speed_mm_s) \
  X(real, retract_length) \
  X(real, retract_speed_mm_s) \
  X(boolean, mesh_embed) \
  X(text, mesh_name) \
  X(real, mesh_thickness) \
  X(real, mesh_bond_factor) \
  X(integer, mesh_lower_layers) \
  X(real, layer_height) \
  X(real, first_layer_height) \
  X(real, line_width) \
  X(integer, wall_count) \
  X(integer, top_layers) \
  X(integer, bottom_layers) \
  X(real, infill_density) \
  X(real, infill_angle_deg) \
  X(real, infill_overlap_percent) \
  X(boolean, gap_fill) \
  X(real, path_resolution_mm) \
  X(real, path_deviation_mm) \
  X(boolean, center_part) \
  X(boolean, repair_part) \
  X(real, repair_weld_tolerance) \
  X(real, repair_max_hole_perimeter) \
  X(real, first_layer_speed_mm_s) \
  X(real, outer_wall_speed_mm_s) \
  X(real, inner_wall_speed_mm_s) \
  X(real, skin_speed_mm_s) \
  X(real, infill_speed_mm_s) \
  X(real, travel_speed_mm_s) \
  X(real, retract_min_travel) \
  X(real, travel_lift) \
  X(rules, region_rules) \
  X(real, sheet_width) \
  X(real, sheet_depth) \
  X(real, sheet_margin) \
  X(real, sheet_gap) \
  X(real, cut_kerf)
// clang-format on

namespace key_type {
using integer = std::int64_t;
using real = double;
using boolean = bool;
using text = std::string;
using rules = RegionRules;
}  // namespace key_type

namespace key {
#define ZIPFAB_SETTING_KEY(kind, name) inline constexpr SettingKey<key_type::kind> name{#name};
ZIPFAB_SETTING_KEYS(ZIPFAB_SETTING_KEY)
#undef ZIPFAB_SETTING_KEY
}  // namespace key

}  // namespace zipfab::profiles
