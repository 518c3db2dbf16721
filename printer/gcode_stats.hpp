// GcodeStats: what a G-code file extrudes, per layer and feature, read back through GcodeReader.
#pragma once

#include <cstddef>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/toolpath.hpp"
#include "printer/gcode_reader.hpp"

namespace zipfab::printer {

struct FeatureStats {
  double filament_mm = 0;  // E of extrusion moves
  double path_mm = 0;      // XY(Z) length of extrusion moves
  std::size_t moves = 0;
  double e_per_mm() const { return path_mm > 0 ? filament_mm / path_mm : 0; }
  void add(const FeatureStats& other);
};

struct LayerStats {
  int index = -1;           // -1: before the first layer comment (start G-code)
  std::optional<double> z;  // ";Z:" of the layer, else the Z of its first extrusion
  std::string region;       // ";REGION:" in force at the layer's first move ("" if none)
  std::map<std::string, FeatureStats> features;  // by ;TYPE: name ("unknown" without one)
  double travel_mm = 0;         // non-extruding moves, XYZ length (Z lifts included)
  std::size_t retractions = 0;  // runs of consecutive retraction/wipe moves, and G10
  std::size_t first_line = 0;
  double filament_mm() const;
};

struct GcodeStats {
  std::size_t lines = 0;
  std::size_t commands = 0;
  std::vector<LayerStats> layers;  // in file order; a layer index seen again is merged
  std::map<std::string, FeatureStats> features;  // totals
  double filament_mm = 0;
  double travel_mm = 0;
  std::size_t retractions = 0;
  double estimated_time_s = 0;  // GcodeTimeEstimate at the given acceleration
  bool has_extrusion = false;
  geometry::BoundingBox3 extrusion_box;
  std::vector<GcodeHostLine> host_lines;

  int layer_count() const;  // layers with index >= 0
  const LayerStats* layer(int index) const;
  nlohmann::json to_json() const;
};

// Reads a whole stream. Throws GcodeError (an InputError) for a malformed move and for input that
// is not text (a NUL byte), naming the line.
GcodeStats compute_gcode_stats(std::istream& in, double acceleration_mm_s2 = 1000);

}  // namespace zipfab::printer
