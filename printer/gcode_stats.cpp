#include "printer/gcode_stats.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "printer/gcode_time_estimate.hpp"
#include "printer/marlin_arc.hpp"

namespace zipfab::printer {

namespace {

// An arc into the estimate as the firmware plans it, in Marlin's segments (junctions nearly
// straight); without a centre, along its length in the chord's direction.
void add_arc(GcodeTimeEstimate& estimate, const GcodeMove& move, const GcodeCommand& command) {
  const ArcAxes start{move.from.x, move.from.y, move.from.z, 0};
  const ArcAxes target{move.to.x, move.to.y, move.to.z, move.delta_e};
  const auto arc = MarlinArc::from_words(start, target, command.name == "G2", command);
  const double feed_mm_s = move.feed_mm_min / 60.0;
  if (arc && arc->fits_firmware()) {
    ArcAxes at = start;
    for (const auto& p : arc->segments()) {
      estimate.add_move(p.x - at.x, p.y - at.y, p.z - at.z, p.e - at.e, feed_mm_s);
      at = p;
    }
    return;
  }
  const double dx = move.to.x - move.from.x, dy = move.to.y - move.from.y,
               dz = move.to.z - move.from.z;
  const double chord = std::hypot(dx, dy, dz);
  const double scale = chord > 0 ? move.length / chord : 0;
  estimate.add_move(dx * scale, dy * scale, dz * scale, move.delta_e, feed_mm_s);
}

// Rounds for the JSON so that figures read like the G-code they come from.
double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

nlohmann::json feature_json(const FeatureStats& feature) {
  return {{"filament_mm", rounded(feature.filament_mm, 5)},
          {"path_mm", rounded(feature.path_mm, 3)},
          {"e_per_mm", rounded(feature.e_per_mm(), 6)},
          {"moves", feature.moves}};
}

nlohmann::json features_json(const std::map<std::string, FeatureStats>& features) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, feature] : features) out[name] = feature_json(feature);
  return out;
}

nlohmann::json box_json(const geometry::BoundingBox3& box) {
  return {{"min", {rounded(box.min_x, 3), rounded(box.min_y, 3), rounded(box.min_z, 3)}},
          {"max", {rounded(box.max_x, 3), rounded(box.max_y, 3), rounded(box.max_z, 3)}}};
}

}  // namespace

void FeatureStats::add(const FeatureStats& other) {
  filament_mm += other.filament_mm;
  path_mm += other.path_mm;
  moves += other.moves;
}

double LayerStats::filament_mm() const {
  double total = 0;
  for (const auto& [name, feature] : features) total += feature.filament_mm;
  return total;
}

int GcodeStats::layer_count() const {
  return static_cast<int>(std::count_if(layers.begin(), layers.end(),
                                        [](const auto& layer) { return layer.index >= 0; }));
}

const LayerStats* GcodeStats::layer(int index) const {
  for (const auto& layer : layers)
    if (layer.index == index) return &layer;
  return nullptr;
}

namespace {

// An extruding move into its layer's feature and into the extrusion box.
void add_extrusion(GcodeStats& stats, LayerStats& layer, const GcodeMove& move) {
  if (!layer.z) layer.z = move.to.z;
  const std::string name = move.feature.empty() ? "unknown" : std::string(move.feature);
  auto& feature = layer.features[name];
  feature.filament_mm += move.delta_e;
  feature.path_mm += move.length;
  ++feature.moves;
  auto& box = stats.extrusion_box;
  for (const auto& p : {move.from, move.to}) {
    if (!stats.has_extrusion) {
      stats.has_extrusion = true;
      box = {p.x, p.y, p.z, p.x, p.y, p.z};
    }
    box.include(p.x, p.y, p.z);
  }
}

// The whole file's features, filament, travel and retractions: the sums of its layers'.
void add_up_layers(GcodeStats& stats) {
  for (const auto& layer : stats.layers) {
    for (const auto& [name, feature] : layer.features) {
      stats.features[name].add(feature);
      stats.filament_mm += feature.filament_mm;
    }
    stats.travel_mm += layer.travel_mm;
    stats.retractions += layer.retractions;
  }
}

}  // namespace

GcodeStats compute_gcode_stats(std::istream& in, double acceleration_mm_s2) {
  GcodeStats stats;
  GcodeReader reader;
  GcodeTimeEstimate estimate(acceleration_mm_s2);
  std::unordered_map<int, std::size_t> slot_of;  // layer index -> position in stats.layers
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t slot = none;  // the layer being read (an index: stats.layers grows)
  bool in_retraction = false;
  bool layer_moved = false;  // until the layer's first move, its region follows ;REGION:

  auto layer_slot = [&](int index) -> std::size_t {
    auto [it, inserted] = slot_of.try_emplace(index, stats.layers.size());
    if (inserted) {
      stats.layers.emplace_back();
      stats.layers.back().index = index;
      stats.layers.back().first_line = reader.line_number();
      stats.layers.back().region = reader.region();
    }
    return it->second;
  };

  std::string line;
  while (std::getline(in, line)) {
    if (line.find('\0') != std::string::npos)
      throw GcodeError(
          "line " + std::to_string(reader.line_number() + 1) + ": not G-code text (a NUL byte)",
          reader.line_number() + 1);
    const GcodeMove* move = reader.read_line(line);
    if (reader.layer_started()) {
      slot = layer_slot(reader.layer());
      in_retraction = false;
      layer_moved = false;
    }
    if (slot != none && !layer_moved) stats.layers[slot].region = reader.region();
    if (reader.layer_z_known() && slot != none && stats.layers[slot].index == reader.layer() &&
        !stats.layers[slot].z)
      stats.layers[slot].z = reader.layer_z();
    if (reader.dwell_s() > 0) estimate.add_dwell(reader.dwell_s());
    if (!move) continue;
    if (slot == none) slot = layer_slot(-1);
    layer_moved = true;
    LayerStats* current = &stats.layers[slot];
    const double dx = move->to.x - move->from.x, dy = move->to.y - move->from.y,
                 dz = move->to.z - move->from.z;
    if (move->arc) {
      add_arc(estimate, *move, reader.command());
    } else {
      estimate.add_move(dx, dy, dz, move->delta_e, move->feed_mm_min / 60.0);
    }
    switch (move->kind) {
      case MoveKind::extrusion:
        add_extrusion(stats, *current, *move);
        in_retraction = false;
        break;
      case MoveKind::retraction:
      case MoveKind::wipe:
        if (!in_retraction) ++current->retractions;
        in_retraction = true;
        if (move->kind == MoveKind::wipe) current->travel_mm += move->length;
        break;
      case MoveKind::unretraction:
        in_retraction = false;
        break;
      case MoveKind::travel:
        current->travel_mm += move->length;
        if (move->length > 0) in_retraction = false;
        break;
    }
  }
  stats.lines = reader.line_number();
  stats.commands = reader.command_count();
  stats.host_lines = reader.host_lines();
  stats.estimated_time_s = estimate.total_s();
  add_up_layers(stats);
  return stats;
}

nlohmann::json GcodeStats::to_json() const {
  nlohmann::json out;
  out["lines"] = lines;
  out["commands"] = commands;
  out["layer_count"] = layer_count();
  nlohmann::json layer_list = nlohmann::json::array();
  for (const auto& layer : layers) {
    nlohmann::json entry;
    entry["index"] = layer.index;
    entry["z"] = layer.z ? nlohmann::json(rounded(*layer.z, 3)) : nlohmann::json(nullptr);
    entry["region"] = layer.region;
    entry["first_line"] = layer.first_line;
    entry["filament_mm"] = rounded(layer.filament_mm(), 5);
    entry["features"] = features_json(layer.features);
    entry["travel_mm"] = rounded(layer.travel_mm, 3);
    entry["retractions"] = layer.retractions;
    layer_list.push_back(std::move(entry));
  }
  out["layers"] = std::move(layer_list);
  nlohmann::json totals;
  totals["filament_mm"] = rounded(filament_mm, 5);
  totals["features"] = features_json(features);
  totals["travel_mm"] = rounded(travel_mm, 3);
  totals["retractions"] = retractions;
  totals["estimated_time_s"] = rounded(estimated_time_s, 1);
  out["totals"] = std::move(totals);
  out["bounding_box"] = has_extrusion ? box_json(extrusion_box) : nlohmann::json(nullptr);
  nlohmann::json hosts = nlohmann::json::array();
  for (const auto& host : host_lines)
    hosts.push_back({{"line", host.line}, {"text", host.text}, {"layer", host.layer}});
  out["host_commands"] = std::move(hosts);
  return out;
}

}  // namespace zipfab::printer
