#include "printer/print_manifest.hpp"

#include <cmath>

#include "printer/print_version.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

namespace {

double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

nlohmann::json box_json(const geometry::BoundingBox3& box) {
  return {{"min", {rounded(box.min_x, 3), rounded(box.min_y, 3), rounded(box.min_z, 3)}},
          {"max", {rounded(box.max_x, 3), rounded(box.max_y, 3), rounded(box.max_z, 3)}}};
}

}  // namespace

nlohmann::json PrintManifest::make(const geometry::LayerStack& stack,
                                   const profiles::Settings& settings, const GcodeSummary& summary,
                                   std::string_view input_sha256,
                                   std::string_view gcode_file_name) {
  nlohmann::json out;
  out["generator"] = std::string(generator_name);
  out["generator_version"] = std::string(generator_version);
  out["gcode_file"] = std::string(gcode_file_name);
  out["input_sha256"] = std::string(input_sha256);
  out["layer_count"] = stack.layers.size();
  nlohmann::json layers = nlohmann::json::array();
  for (std::size_t i = 0; i < stack.layers.size(); ++i) {
    const auto& layer = stack.layers[i];
    nlohmann::json entry = {{"index", layer.index},
                            {"z", rounded(layer.z, 3)},
                            {"height", rounded(layer.height, 3)},
                            {"region", std::string(profiles::to_string(layer.region))}};
    if (i < summary.layer_loads.size()) {
      const auto& load = summary.layer_loads[i];
      entry["commands"] = load.commands;
      entry["time_s"] = rounded(load.time_s, 2);
      entry["lines_per_s"] = load.time_s > 0 ? rounded(load.commands / load.time_s, 1) : 0.0;
    }
    layers.push_back(std::move(entry));
  }
  out["layers"] = std::move(layers);
  out["link_budget"] = link_budget(settings, summary).to_json();
  nlohmann::json pauses = nlohmann::json::array();
  const std::string& mode = settings.get(profiles::key::pause_mode);
  for (std::size_t i = 0; i < summary.pauses.size(); ++i) {
    const auto& pause = summary.pauses[i];
    pauses.push_back({{"after_layer", pause.after_layer},
                      {"z", rounded(pause.z, 3)},
                      {"reason", pause.reason},
                      {"mode", mode},
                      {"line", i < summary.pause_lines.size() ? summary.pause_lines[i] : 0}});
  }
  out["pauses"] = std::move(pauses);
  out["bonding_flow"] = rounded(stack.bonding_flow, 6);
  out["filament_mm"] = rounded(summary.filament_mm, 5);
  out["filament_g"] = rounded(summary.filament_g, 3);
  out["estimated_time_s"] = rounded(summary.estimated_time_s, 1);
  out["bounding_box"] =
      summary.has_extrusion ? box_json(summary.extrusion_box) : nlohmann::json(nullptr);
  out["part_box"] = box_json(stack.part_box);
  out["gcode_lines"] = summary.lines;
  out["settings"] = settings_json(settings);
  return out;
}

LinkBudget PrintManifest::link_budget(const profiles::Settings& settings,
                                      const GcodeSummary& summary) {
  return LinkBudget(summary.layer_loads,
                    static_cast<double>(settings.get(profiles::key::serial_baud)),
                    settings.get(profiles::key::link_reply_latency_ms));
}

nlohmann::json PrintManifest::settings_json(const profiles::Settings& settings) {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& [key, entry] : settings.entries())
    values[key] = profiles::Settings::value_text(entry);
  return values;
}

profiles::Settings PrintManifest::settings_from(const nlohmann::json& manifest,
                                                const std::string& where) {
  auto settings = profiles::Settings::defaults();
  for (const auto& [key, value] : manifest.at("settings").items())
    settings.set_from_text(key, value.get<std::string>(), where);
  return settings;
}

std::string PrintManifest::file_name(std::string_view stem) {
  return std::string(stem) + ".manifest.json";
}

}  // namespace zipfab::printer
