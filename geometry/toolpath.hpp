// LayerStack: the sliced part as typed, ordered extrusion paths per layer (slicer -> G-code
// writer).
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "profiles/region_rules.hpp"

namespace zipfab::geometry {

struct Point2 {
  double x = 0;  // mm, bed coordinates
  double y = 0;
};

struct ExtrusionPath {
  profiles::Feature feature = profiles::Feature::infill;
  std::vector<Point2> points;  // in print order
  bool closed = false;         // a loop: the nozzle returns to points.front() at the end
  double width = 0.4;          // mm
  double flow = 1.0;  // region-rule multiplier (extrusion_multiplier is applied by the writer)
  // The straight travel from the previous path's end to points.front() stays over the part's
  // own area, so the writer need not retract for it (an ooze there lands on the part).
  bool travel_inside = false;
};

struct LayerToolpaths {
  int index = 0;      // 0-based over the whole print
  double z = 0;       // mm, nozzle height when printing this layer (top of the layer)
  double height = 0;  // mm, layer thickness
  profiles::Region region = profiles::Region::plain;
  int region_layer = 0;              // index of this layer inside its region
  std::vector<ExtrusionPath> paths;  // in print order
};

// Where the print stops for the operator to lay the mesh.
struct PausePoint {
  int after_layer = 0;  // index of the last layer printed before the pause
  double z = 0;         // mm, top of that layer (the surface the mesh is laid on)
  std::string reason = "mesh";
};

struct BoundingBox3 {
  double min_x = 0, min_y = 0, min_z = 0;
  double max_x = 0, max_y = 0, max_z = 0;

  // Grows the box to hold the point.
  void include(double x, double y, double z) {
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
    min_z = std::min(min_z, z);
    max_x = std::max(max_x, x);
    max_y = std::max(max_y, y);
    max_z = std::max(max_z, z);
  }
};

struct LayerStack {
  std::vector<LayerToolpaths> layers;
  std::optional<PausePoint> mesh_pause;
  double bonding_flow =
      0;                  // flow of the first upper layer's non-outer-wall features; 0 without mesh
  BoundingBox3 part_box;  // mm, the part as placed on the bed
};

}  // namespace zipfab::geometry
