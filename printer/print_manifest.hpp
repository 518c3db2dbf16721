// PrintManifest: the JSON written beside the G-code (<stem>.manifest.json): layers, pauses,
// filament, time, settings.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "geometry/toolpath.hpp"
#include "printer/gcode_writer.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

// The manifest's keys (docs/gcode.md):
//   generator, generator_version, gcode_file, input_sha256,
//   layer_count, layers [{index, z, height, region, commands, time_s, lines_per_s}],
//   link_budget {baud, reply_latency_ms, busiest_layer, lines_per_s, ping_pong_lines_s, share},
//   pauses [{after_layer, z, reason, mode,
//   line}], bonding_flow, filament_mm, filament_g, estimated_time_s, bounding_box {min [x,y,z], max
//   [x,y,z]} of the extrusions as written (null if none), part_box {min, max} of the part as
//   placed, gcode_lines, settings {key: text value as in a YAML profile}, for every setting.
// Lengths are rounded to the G-code's precisions (z 3 decimals, filament 5).
struct PrintManifest {
  static nlohmann::json make(const geometry::LayerStack& stack, const profiles::Settings& settings,
                             const GcodeSummary& summary, std::string_view input_sha256,
                             std::string_view gcode_file_name);

  // Each layer's line rate against the printer's link (serial_baud, link_reply_latency_ms).
  static LinkBudget link_budget(const profiles::Settings& settings, const GcodeSummary& summary);

  // The "settings" object: every setting's text value, as in a YAML profile.
  static nlohmann::json settings_json(const profiles::Settings& settings);
  // The settings a manifest was written with (its "settings" object over the defaults); errors
  // name `where`.
  static profiles::Settings settings_from(const nlohmann::json& manifest, const std::string& where);

  // "<stem>.manifest.json"
  static std::string file_name(std::string_view stem);
};

}  // namespace zipfab::printer
