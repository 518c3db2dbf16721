#include "printer/source_slicer.hpp"

#include <algorithm>
#include <array>

#include "printer/gcode_text.hpp"

namespace zipfab::printer {

namespace {

// Feature type names as the slicers write them after ";TYPE:". Names do not collide between
// slicers, so one table serves every file (a generic file may come from any of them).
constexpr std::array<std::string_view, 4> outer_wall_names = {
    "WALL-OUTER",          // CuraEngine
    "External perimeter",  // PrusaSlicer, SuperSlicer
    "outer_wall",          // zipfab
    "Outer wall",          // OrcaSlicer, Bambu Studio
};
// Perimeters printed over air: PrusaSlicer gives the outer one this type too (the first layer
// above a gap in the model has no "External perimeter"), so they are kept like the outer wall.
constexpr std::array<std::string_view, 2> overhang_wall_names = {"Overhang perimeter",
                                                                 "Overhang wall"};
constexpr std::array<std::string_view, 5> bridge_names = {
    "Bridge infill", "Overhang perimeter", "Bridge", "Internal Bridge", "Overhang wall"};
constexpr std::array<std::string_view, 29> part_names = {
    // CuraEngine
    "WALL-INNER", "SKIN", "FILL", "SUPPORT", "SUPPORT-INTERFACE", "SUPPORT-INFILL",
    // PrusaSlicer
    "Perimeter", "Internal infill", "Solid infill", "Top solid infill", "Bridge infill", "Gap fill",
    "Support material", "Support material interface", "Mixed", "Thin wall",
    // zipfab
    "inner_wall", "skin", "infill",
    // OrcaSlicer, Bambu Studio
    "Inner wall", "Sparse infill", "Internal solid infill", "Top surface", "Bottom surface",
    "Bridge", "Gap infill", "Internal Bridge", "Support", "Support interface"};
constexpr std::array<std::string_view, 9> off_part_names = {
    "SKIRT", "PRIME-TOWER",                                     // CuraEngine
    "Skirt", "Skirt/Brim",  "Wipe tower", "Custom", "Ironing",  // PrusaSlicer
    "Brim",  "Prime tower",                                     // OrcaSlicer, Bambu Studio
};

template <std::size_t N>
bool contains(const std::array<std::string_view, N>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The comment text of a line that is only a comment ("" otherwise), trimmed.
std::string_view comment_only(std::string_view line) {
  line = trim(line);
  if (line.empty() || line.front() != ';') return {};
  return trim(line.substr(1));
}

std::string_view after_prefix(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix ? trim(text.substr(prefix.size()))
                                                 : std::string_view{};
}

// "PrusaSlicer 2.5.0 on 2026-12-15 at ..." -> "PrusaSlicer 2.5.0".
std::string generator_name(std::string_view text) {
  auto on = text.find(" on ");
  return std::string(trim(on == std::string_view::npos ? text : text.substr(0, on)));
}

std::optional<GcodeFlavour> flavour_from_cura(std::string_view text) {
  // Cura's "RepRap (Marlin/Sprinter)" writes "Marlin"; "RepRap (RepRap)" writes "RepRap".
  if (text == "Marlin" || text == "Marlin(Volumetric)") return GcodeFlavour::marlin;
  if (text == "RepRap") return GcodeFlavour::reprap;
  return std::nullopt;
}

std::optional<GcodeFlavour> flavour_from_prusaslicer(std::string_view text) {
  if (text.substr(0, 6) == "marlin") return GcodeFlavour::marlin;  // marlin, marlin2, marlinlegacy
  if (text == "reprapfirmware") return GcodeFlavour::reprap;
  if (text == "klipper") return GcodeFlavour::klipper;
  return std::nullopt;
}

}  // namespace

std::string_view to_string(SourceSlicer slicer) {
  switch (slicer) {
    case SourceSlicer::prusaslicer:
      return "PrusaSlicer";
    case SourceSlicer::cura:
      return "Cura";
    case SourceSlicer::zipfab:
      return "zipfab";
    case SourceSlicer::generic:
      return "generic";
  }
  return "?";
}

std::string_view to_string(LayerMarkers markers) {
  switch (markers) {
    case LayerMarkers::layer_n:
      return ";LAYER:<n>";
    case LayerMarkers::layer_change:
      return ";LAYER_CHANGE/;Z:";
    case LayerMarkers::none:
      return "Z of extrusions";
  }
  return "?";
}

FeatureClass SlicerConventions::classify(std::string_view type) const {
  if (type.empty()) return FeatureClass::none;
  if (contains(outer_wall_names, type) || contains(overhang_wall_names, type))
    return FeatureClass::outer_wall;
  if (contains(part_names, type)) return FeatureClass::part;
  if (contains(off_part_names, type)) return FeatureClass::off_part;
  return FeatureClass::unknown;
}

bool SlicerConventions::is_bridge(std::string_view type) {
  return contains(bridge_names, type);
}

std::string SlicerConventions::description() const {
  std::string out = generator.empty() ? std::string(to_string(slicer)) : generator;
  out += ": layers from ";
  out += to_string(markers);
  if (z_move_before_marker) out += " (Z move before the marker)";
  if (!has_feature_types) {
    out += ", no feature types";
  } else if (!outer_wall_types.empty()) {
    out += ", outer wall `";
    out += outer_wall_types.front();
    out += '`';
  }
  if (flavour) {
    out += ", flavour ";
    out += to_string(*flavour);
  }
  return out;
}

void SlicerDetector::add_line(std::string_view line) {
  // Headers sit at the top: PrusaSlicer's and zipfab's first, Cura's after ";FLAVOR:" and a few
  // figures.
  constexpr std::size_t header_lines = 200;
  ++lines_;
  const std::string_view comment = comment_only(line);
  if (comment.empty()) return;
  if (lines_ <= header_lines) {
    if (auto rest = after_prefix(comment, "generated by");
        !rest.empty() && found_.generator_line == 0) {
      found_.generator = generator_name(rest);
      found_.generator_line = lines_;
      if (rest.substr(0, 11) == "PrusaSlicer" || rest.substr(0, 11) == "SuperSlicer")
        found_.slicer = SourceSlicer::prusaslicer;
      else if (rest.substr(0, 6) == "zipfab")
        found_.slicer = SourceSlicer::zipfab;
      return;
    }
    if (auto cura = after_prefix(comment, "Generated with"); !cura.empty()) {
      found_.generator = generator_name(cura);
      found_.generator_line = lines_;
      if (cura.substr(0, 4) == "Cura") found_.slicer = SourceSlicer::cura;
      return;
    }
    if (auto flavor = after_prefix(comment, "FLAVOR:"); !flavor.empty()) {
      cura_flavour_seen_ = true;
      found_.flavour = flavour_from_cura(flavor);
      return;
    }
    if (auto ours = after_prefix(comment, "flavour:");
        !ours.empty() && found_.slicer == SourceSlicer::zipfab) {
      found_.flavour = gcode_flavour_from_string(ours.substr(0, ours.find(',')));
      return;
    }
  }
  if (comment.substr(0, 6) == "LAYER:")
    ++layer_n_;
  else if (comment == "LAYER_CHANGE")
    ++layer_change_;
  else if (comment.substr(0, 5) == "TYPE:")
    found_.has_feature_types = true;
  else if (auto flavor = after_prefix(comment, "gcode_flavor ="); !flavor.empty())
    prusaslicer_flavour_ = flavour_from_prusaslicer(flavor);  // in PrusaSlicer's config footer
}

SlicerConventions SlicerDetector::result() const {
  SlicerConventions conventions = found_;
  // ";FLAVOR:" without the "Generated with" line: still CuraEngine's layout.
  if (conventions.slicer == SourceSlicer::generic && cura_flavour_seen_ &&
      conventions.generator.empty()) {
    conventions.slicer = SourceSlicer::cura;
    conventions.generator = "CuraEngine";
  }
  if (conventions.slicer == SourceSlicer::prusaslicer && !conventions.flavour)
    conventions.flavour = prusaslicer_flavour_;
  // PrusaSlicer's own marker wins when a custom layer G-code adds ";LAYER:" lines as well.
  if (layer_change_ > 0)
    conventions.markers = LayerMarkers::layer_change;
  else if (layer_n_ > 0)
    conventions.markers = LayerMarkers::layer_n;

  switch (conventions.slicer) {
    case SourceSlicer::cura:
      conventions.z_move_before_marker = true;
      conventions.outer_wall_types = {"WALL-OUTER"};
      break;
    case SourceSlicer::prusaslicer:
      conventions.outer_wall_types = {"External perimeter"};
      break;
    case SourceSlicer::zipfab:
      conventions.writes_empty_layers = true;
      conventions.outer_wall_types = {"outer_wall"};
      break;
    case SourceSlicer::generic:
      conventions.outer_wall_types.assign(outer_wall_names.begin(), outer_wall_names.end());
      break;
  }
  return conventions;
}

SlicerConventions detect_source_slicer(const std::vector<std::string>& lines) {
  SlicerDetector detector;
  for (const auto& line : lines) detector.add_line(line);
  return detector.result();
}

}  // namespace zipfab::printer
