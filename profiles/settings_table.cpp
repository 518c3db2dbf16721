#include "profiles/settings_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "profiles/setting_keys.hpp"

namespace zipfab::profiles {

namespace {

using T = SettingType;
using G = SettingGroup;

// Ranges are deliberately generous: they catch typos and unit mistakes (a bed in metres, a
// temperature in Fahrenheit), not unusual but real machines.
const std::vector<SettingDef>& build_table() {
  // clang-format off
  static const std::vector<SettingDef> table = {
      // --- printer ---
      {"printer_name", T::string, G::printer, "", "generic", 0, 0, {}, "Name shown in summaries and the manifest."},
      {"bed_width", T::real, G::printer, "mm", "200", 10, 2000, {}, "Usable bed size along X."},
      {"bed_depth", T::real, G::printer, "mm", "200", 10, 2000, {}, "Usable bed size along Y."},
      {"max_height", T::real, G::printer, "mm", "200", 5, 2000, {}, "Usable build height along Z."},
      {"bed_margin", T::real, G::printer, "mm", "5", 0, 100, {}, "Distance kept from the bed edges when placing parts."},
      {"nozzle_diameter", T::real, G::printer, "mm", "0.4", 0.1, 2.0, {}, "Nozzle orifice diameter."},
      {"filament_diameter", T::real, G::printer, "mm", "1.75", 1.0, 3.5, {}, "Filament diameter the extruder takes."},
      {"gcode_flavour", T::choice, G::printer, "", "marlin", 0, 0, {"marlin", "reprap", "klipper"}, "Firmware dialect of the G-code written."},
      {"relative_e", T::boolean, G::printer, "", "false", 0, 0, {}, "Relative extrusion distances (M83) instead of absolute (M82)."},
      {"start_gcode", T::text, G::printer, "", "G28\nG92 E0", 0, 0, {}, "Start G-code; {setting_name} placeholders are replaced."},
      {"end_gcode", T::text, G::printer, "", "M104 S0\nM140 S0\nM84", 0, 0, {}, "End G-code; {setting_name} placeholders are replaced."},
      {"cancel_gcode", T::text, G::printer, "", "M104 S0\nM140 S0\nM107\nG91\nG1 Z10 F600\nG90\nG1 X{park_x} Y{park_y} F6000\nM84", 0, 0, {}, "Sent when a job is cancelled: heaters off, lift, park, motors off."},
      {"park_x", T::real, G::printer, "mm", "0", -50, 2000, {}, "X of the park position at a pause."},
      {"park_y", T::real, G::printer, "mm", "200", -50, 2000, {}, "Y of the park position at a pause."},
      {"pause_lift", T::real, G::printer, "mm", "20", 0, 200, {}, "Z lift above the part at a pause, relative to the print Z."},
      {"pause_retract_length", T::real, G::printer, "mm", "2", 0, 20, {}, "Filament retracted before parking at a pause."},
      {"pause_mode", T::choice, G::printer, "", "host", 0, 0, {"host", "m0", "m600", "m25"}, "How the mesh pause is done: `host` writes a `@pause mesh` marker the zipfab streamer " "executes; m0/m600/m25 write the full firmware sequence for printing from the printer's own " "storage."},
      {"serial_baud", T::integer, G::printer, "baud", "115200", 9600, 4000000, {}, "Serial baud rate."},
      {"temperature_poll_s", T::real, G::printer, "s", "5", 0, 600, {}, "While printing on a firmware without Cap:AUTOREPORT_TEMP, the streamer asks M105 this often so the temperatures shown stay live (OctoPrint's default is 5 s; 0 = never)."},
      {"link_reply_latency_ms", T::real, G::printer, "ms", "4", 0, 1000, {}, "How long the printer takes to answer a line, as the host sees it (the USB bridge's latency timer and the firmware's loop; 1-4 ms for a board's own USB or a CH340, 16 ms for an FTDI adapter's default). Used for the manifest's link budget."},
      {"link_line_rate_percent", T::real, G::printer, "%", "60", 0, 100, {}, "The G-code writer slows a layer whose lines would come faster than this share of what serial_baud carries one line at a time (with link_reply_latency_ms), so that the planner never runs dry on a USB link (0 = no limit)."},
      {"arc_fitting", T::boolean, G::printer, "", "false", 0, 0, {}, "The G-code writer replaces runs of segments that lie on a circle within path_deviation_mm by one G2/G3 arc (as PrusaSlicer's arc_fitting and ArcWelder do): far fewer lines on curves. Only for firmware with arcs (Marlin's ARC_SUPPORT, Klipper's [gcode_arcs]); a printer whose M115 reports Cap:ARCS:0 gets each arc as the G1 segments Marlin would cut it into, from the streamer."},
      {"rx_buffer_bytes", T::integer, G::printer, "bytes", "128", 32, 65536, {}, "Firmware serial receive buffer size (Marlin RX_BUFFER_SIZE)."},
      {"command_buffer_lines", T::integer, G::printer, "lines", "4", 1, 256, {}, "Firmware command queue length (Marlin BUFSIZE)."},
      {"max_line_bytes", T::integer, G::printer, "bytes", "96", 32, 1024, {}, "Longest line the firmware accepts (Marlin MAX_CMD_SIZE)."},
      {"credit_clean_lines", T::integer, G::printer, "lines", "1000", 0, 100000000, {}, "Window `auto`: after a line error the streamer sends one line at a time (a tail of a flushed line cannot then run out of order); after this many lines acknowledged without an error it takes the credit window again (0 = never)."},
      {"stray_command", T::choice, G::printer, "", "pause", 0, 0, {"pause", "warn"}, "What an ok for a line zipfab never numbered gets (the firmware ran the tail of a flushed line, perhaps a move out of order): `pause` parks the print for the operator to look at the part, `warn` only says so."},
      {"max_acceleration_mm_s2", T::real, G::printer, "mm/s²", "1000", 50, 100000, {}, "Acceleration used for the time estimate."},
      {"max_z_speed_mm_s", T::real, G::printer, "mm/s", "10", 0.5, 200, {}, "Fastest Z move (layer changes, lifts)."},
      {"idle_timeout_s", T::real, G::printer, "s", "0", 0, 604800, {}, "The shortest of the firmware's own idle and safety timers that end a pause on an idle machine (Marlin's hotend idle timeout, Prusa's safety timer, Klipper's [idle_timeout]); 0 = none. Shown to the operator and used for the keep-awake interval."},
      {"idle_timeout_stops_motors", T::boolean, G::printer, "", "false", 0, 0, {}, "When that timer fires the firmware also switches the motors off (Klipper's idle_timeout runs M84): the head's position is then lost."},
      {"pause_disarm_gcode", T::text, G::printer, "", "", 0, 0, {}, "Sent after parking at a pause: disarms the firmware's idle and safety timers (Marlin `M86 S0` and `M85 S0`, Prusa `M86 S0`, Klipper `SET_IDLE_TIMEOUT TIMEOUT=86400`)."},
      {"pause_restore_gcode", T::text, G::printer, "", "", 0, 0, {}, "Sent at the end of the resume: restores the timers pause_disarm_gcode disarmed (`M86 S{idle_timeout_s}`, `SET_IDLE_TIMEOUT TIMEOUT={idle_timeout_s}`); {setting_name} placeholders are replaced."},
      {"pause_keepalive_gcode", T::string, G::printer, "", "M105", 0, 0, {}, "A harmless command sent while paused (every 5 s, or every third of idle_timeout_s if that is shorter), whatever the auto-report setting: it keeps a firmware awake that restarts its timers on host traffic (Prusa and Klipper restart theirs on a dwell: `G4 P1`)."},
      {"pause_rehome_gcode", T::text, G::printer, "", "G28 X Y", 0, 0, {}, "Sent by `zipfab resume --rehome` when the position was lost while paused (motors off): homes X and Y and keeps Z, which the operator confirms did not move; {park_z} is the parked Z (Klipper: `G28 X Y` then `SET_KINEMATIC_POSITION Z={park_z}`)."},
      // --- material ---
      {"material_name", T::string, G::material, "", "PLA", 0, 0, {}, "Name shown in summaries and the manifest."},
      {"hotend_temperature_c", T::real, G::material, "°C", "210", 0, 450, {}, "Hotend temperature after the first layer."},
      {"first_layer_hotend_temperature_c", T::real, G::material, "°C", "210", 0, 450, {}, "Hotend temperature on the first layer."},
      {"standby_temperature_c", T::real, G::material, "°C", "170", 0, 450, {}, "Hotend temperature while paused for the mesh (low enough not to ooze)."},
      {"bed_temperature_c", T::real, G::material, "°C", "60", 0, 150, {}, "Bed temperature; kept during the mesh pause so the lower part stays stuck."},
      {"first_layer_bed_temperature_c", T::real, G::material, "°C", "60", 0, 150, {}, "Bed temperature on the first layer."},
      {"fan_speed_percent", T::real, G::material, "%", "100", 0, 100, {}, "Part cooling fan after the first layers."},
      {"fan_start_layer", T::integer, G::material, "", "1", 0, 1000, {}, "First layer index with the fan on (0 = from the start)."},
      {"filament_density_g_cm3", T::real, G::material, "g/cm³", "1.24", 0.5, 3.0, {}, "Filament density for the mass estimate."},
      {"extrusion_multiplier", T::real, G::material, "", "1.0", 0.5, 1.5, {}, "Material flow calibration, applied to every extrusion."},
      {"min_layer_time_s", T::real, G::material, "s", "5", 0, 600, {}, "Cooling: a layer that would print faster than this has its extrusions slowed (0 = never), as PrusaSlicer's slowdown_below_layer_time and Cura's cool_min_layer_time."},
      {"min_print_speed_mm_s", T::real, G::material, "mm/s", "10", 1, 500, {}, "The slowest the cooling slow-down goes."},
      {"retract_length", T::real, G::material, "mm", "1", 0, 20, {}, "Retraction on long travel."},
      {"retract_speed_mm_s", T::real, G::material, "mm/s", "35", 1, 200, {}, "Retraction and unretraction speed."},
      // --- mesh ---
      {"mesh_embed", T::boolean, G::mesh, "", "false", 0, 0, {}, "Embed a mesh: lower part, placeholder, pause, bonding layer. Set by loading a mesh " "profile."},
      {"mesh_name", T::string, G::mesh, "", "none", 0, 0, {}, "Name of the embedded mesh (fabric) shown to the operator."},
      {"mesh_thickness", T::real, G::mesh, "mm", "0.3", 0.05, 5, {}, "Thickness of the embedded mesh: the height of the placeholder."},
      {"mesh_bond_factor", T::real, G::mesh, "", "1.10", 1.0, 2.0, {}, "Extra factor of the bonding flow (1 + mesh_thickness / layer_height) x factor."},
      {"mesh_lower_layers", T::integer, G::mesh, "layers", "3", 1, 1000, {}, "Layers printed below the mesh."},
      // --- slicing ---
      {"layer_height", T::real, G::slicing, "mm", "0.3", 0.05, 1.0, {}, "Layer height after the first layer."},
      {"first_layer_height", T::real, G::slicing, "mm", "0.3", 0.05, 1.0, {}, "Height of the first layer."},
      {"line_width", T::real, G::slicing, "mm", "0.4", 0.1, 2.0, {}, "Extrusion line width of every feature."},
      {"wall_count", T::integer, G::slicing, "", "2", 0, 50, {}, "Walls (perimeters) per layer; region rules may change it."},
      {"top_layers", T::integer, G::slicing, "layers", "3", 0, 100, {}, "Solid skin layers under a top surface."},
      {"bottom_layers", T::integer, G::slicing, "layers", "3", 0, 100, {}, "Solid skin layers over a bottom surface."},
      {"infill_density", T::real, G::slicing, "%", "20", 0, 100, {}, "Rectilinear sparse infill density."},
      {"infill_angle_deg", T::real, G::slicing, "°", "45", -180, 180, {}, "Infill and skin line angle; it turns by 90° every layer."},
      {"infill_overlap_percent", T::real, G::slicing, "%", "15", 0, 100, {}, "How far infill and skin lines reach into the innermost wall, in % of the line width."},
      {"gap_fill", T::boolean, G::slicing, "", "true", 0, 0, {}, "Fill gaps too narrow for another wall (thin teeth) with solid lines."},
      {"path_resolution_mm", T::real, G::slicing, "mm", "0.5", 0, 10, {}, "Walls and gap-fill loops lose a point next to a segment shorter than this when the path stays within path_deviation_mm (0 keeps every point). Fewer, longer segments keep a USB link ahead of the planner on curves."},
      {"path_deviation_mm", T::real, G::slicing, "mm", "0.025", 0, 1, {}, "Largest distance the simplified wall may lie from the sliced one, either way (0 keeps every point)."},
      {"center_part", T::boolean, G::slicing, "", "true", 0, 0, {}, "Centre the part on the bed; otherwise keep the file's XY coordinates."},
      {"repair_part", T::boolean, G::slicing, "", "true", 0, 0, {}, "Repair the part's mesh as read (weld, remove degenerate and duplicate facets, orient, stitch, fill small holes) and report what was fixed; false (`--strict`) refuses any defect."},
      {"repair_weld_tolerance", T::real, G::slicing, "mm", "0.01", 0, 1, {}, "Largest distance between points merged by the repair; the distance used is at most 1e-4 of the part's bounding-box diagonal."},
      {"repair_max_hole_perimeter", T::real, G::slicing, "mm", "20", 0, 10000, {}, "Largest hole (by perimeter) the repair fills; a larger hole is refused as an open mesh."},
      {"first_layer_speed_mm_s", T::real, G::slicing, "mm/s", "25", 1, 500, {}, "Print speed of every feature on the first layer."},
      {"outer_wall_speed_mm_s", T::real, G::slicing, "mm/s", "40", 1, 500, {}, "Outer wall speed."},
      {"inner_wall_speed_mm_s", T::real, G::slicing, "mm/s", "50", 1, 500, {}, "Inner wall speed."},
      {"skin_speed_mm_s", T::real, G::slicing, "mm/s", "50", 1, 500, {}, "Top/bottom skin and gap fill speed."},
      {"infill_speed_mm_s", T::real, G::slicing, "mm/s", "60", 1, 500, {}, "Sparse infill speed."},
      {"travel_speed_mm_s", T::real, G::slicing, "mm/s", "150", 1, 1000, {}, "Travel speed."},
      {"retract_min_travel", T::real, G::slicing, "mm", "2", 0, 100, {}, "Travel longer than this retracts."},
      {"travel_lift", T::real, G::slicing, "mm", "0", 0, 10, {}, "Z hop on retracted travel (0 = none)."},
      {"region_rules", T::rules, G::slicing, "", "- {region: placeholder, extrude: false, wall_count: 0, infill: false, skin: false}\n" "- {region: upper, layer: 0, flow: {outer_wall: 1.0, inner_wall: bond, skin: bond, infill: " "bond}}", 0, 0, {}, "Per region (plain, lower, placeholder, upper) and optionally per layer index inside it: " "wall_count, infill, skin, extrude and flow per feature (a number or `bond`). Later rules " "win."},
      // --- sheet (cut sheets: laser, knife or plotter) ---
      {"sheet_width", T::real, G::sheet, "mm", "600", 10, 5000, {}, "Sheet stock size along X for cut sheets."},
      {"sheet_depth", T::real, G::sheet, "mm", "400", 10, 5000, {}, "Sheet stock size along Y for cut sheets."},
      {"sheet_margin", T::real, G::sheet, "mm", "5", 0, 100, {}, "Distance kept from the sheet edges."},
      {"sheet_gap", T::real, G::sheet, "mm", "3", 0, 100, {}, "Distance between the cut paths of neighbouring pieces."},
      {"cut_kerf", T::real, G::sheet, "mm", "0.15", 0, 5, {}, "Width the cutter removes; cut paths are offset by half of it, outward around a piece and inward in its holes (0 = none)."},
  };
  // clang-format on
  return table;
}

}  // namespace

std::string_view to_string(SettingType type) {
  switch (type) {
    case T::integer:
      return "integer";
    case T::real:
      return "real";
    case T::boolean:
      return "boolean";
    case T::string:
      return "string";
    case T::choice:
      return "choice";
    case T::text:
      return "text";
    case T::rules:
      return "rules";
  }
  return "?";
}

std::string_view to_string(SettingGroup group) {
  switch (group) {
    case G::printer:
      return "printer";
    case G::material:
      return "material";
    case G::mesh:
      return "mesh";
    case G::slicing:
      return "slicing";
    case G::sheet:
      return "sheet";
  }
  return "?";
}

const std::vector<SettingDef>& settings_table() {
  return build_table();
}

const SettingDef* find_setting(std::string_view name) {
  static const auto index = [] {
    std::unordered_map<std::string_view, const SettingDef*> map;
    for (const auto& def : build_table()) map.emplace(def.name, &def);
    return map;
  }();
  auto it = index.find(name);
  return it == index.end() ? nullptr : it->second;
}

namespace {

bool key_kind_fits(std::string_view kind, SettingType type) {
  if (kind == "integer") return type == T::integer;
  if (kind == "real") return type == T::real;
  if (kind == "boolean") return type == T::boolean;
  if (kind == "text") return type == T::string || type == T::choice || type == T::text;
  return kind == "rules" && type == T::rules;
}

}  // namespace

std::vector<std::string> setting_key_mismatches() {
  std::vector<std::string> out;
  std::size_t keys = 0;
#define ZIPFAB_CHECK_KEY(kind, name)                                                       \
  ++keys;                                                                                  \
  if (const SettingDef* def = find_setting(#name); def == nullptr)                         \
    out.push_back("key::" #name " has no setting in the table");                           \
  else if (!key_kind_fits(#kind, def->type))                                               \
    out.push_back(fmt::format("key::" #name " is read as " #kind " but the setting is {}", \
                              to_string(def->type)));
  ZIPFAB_SETTING_KEYS(ZIPFAB_CHECK_KEY)
#undef ZIPFAB_CHECK_KEY
  if (keys != build_table().size())
    out.push_back(fmt::format("the table has {} settings and setting_keys.hpp {} keys",
                              build_table().size(), keys));
  return out;
}

namespace {

std::string range_text(const SettingDef& def) {
  if (def.type == T::integer)
    return fmt::format("{} … {}", static_cast<long long>(def.min), static_cast<long long>(def.max));
  if (def.type == T::real) return fmt::format("{} … {}", def.min, def.max);
  if (def.type == T::choice) {
    std::string out;
    for (auto choice : def.choices) out += (out.empty() ? "" : ", ") + std::string(choice);
    return out;
  }
  return "";
}

std::string one_line(std::string_view text) {
  std::string out;
  for (char c : text) out += c == '\n' ? std::string("\\n") : std::string(1, c);
  return out;
}

}  // namespace

std::string settings_table_markdown() {
  std::string out =
      "# Settings\n\n"
      "Generated from `profiles/settings_table.cpp` by `zipfab settings --markdown`; do not "
      "edit.\n\n"
      "Layering: built-in defaults < printer profile < material profile < mesh profile < "
      "`--set key=value`. A printer file may set printer and slicing keys, a material file "
      "material and slicing keys, a mesh file mesh and slicing keys; sheet keys are set with a "
      "design's `set:` or `--set`. Unknown keys, wrong types "
      "and values out of range are errors naming the file, line and key.\n\n"
      "A profile may start from another of its kind with `inherits: NAME` (a profile beside it, "
      "else a shipped one: `inherits: generic-marlin`) or `inherits: FILE` (relative to it); the "
      "parent's keys are applied first, so the file only lists what differs (the shipped "
      "`creality-ender3` inherits `generic-marlin`). A loop is an error naming the chain.\n";
  for (auto group : {G::printer, G::material, G::mesh, G::slicing, G::sheet}) {
    out += fmt::format(
        "\n## {}\n\n| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n",
        to_string(group));
    for (const auto& def : build_table()) {
      if (def.group != group) continue;
      std::string shown = one_line(def.default_value);
      if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
      out += fmt::format("| `{}` | {} | {} | `{}` | {} | {} |\n", def.name, to_string(def.type),
                         def.unit, shown, range_text(def), def.help);
    }
  }
  out +=
      "\n## Region rules\n\n"
      "`region_rules` is a YAML list. Each rule names a `region` and, optionally, the `layer` "
      "index inside that region (0 = its first layer); then any of `wall_count`, `infill`, "
      "`skin`, `extrude` and `flow` (a map from feature type to a multiplier or `bond`). "
      "`bond` is `(1 + mesh_thickness / layer_height) × mesh_bond_factor` for the layer it "
      "applies to. The default rules:\n\n```yaml\nregion_rules:\n" +
      [] {
        std::string text(find_setting("region_rules")->default_value);
        std::string indented = "  ";
        for (char c : text) indented += c == '\n' ? std::string("\n  ") : std::string(1, c);
        return indented;
      }() +
      "\n```\n";
  return out;
}

std::string settings_table_text() {
  std::string out;
  for (auto group : {G::printer, G::material, G::mesh, G::slicing, G::sheet}) {
    out += fmt::format("[{}]\n", to_string(group));
    for (const auto& def : build_table()) {
      if (def.group != group) continue;
      std::string shown = one_line(def.default_value);
      if (shown.size() > 30) shown = shown.substr(0, 27) + "...";
      out += fmt::format("  {:<34} {:<8} {:<7} {:<30} {}\n", def.name, to_string(def.type),
                         def.unit, shown, range_text(def));
      out += fmt::format("  {:<34} {}\n", "", def.help);
    }
  }
  return out;
}

}  // namespace zipfab::profiles
