// PlateItem: one thing a kind lays on a plate or a sheet (a chain segment, a connector, a cut
// piece): its numbered outlines, the mesh area to cover, its label and its colour group.
#pragma once

#include <string>
#include <vector>

#include "geometry/polygon_ops.hpp"

namespace zipfab::geometry {

// One numbered outline of an item (a tooth, a piece).
struct ItemPiece {
  Polygons2 outline;  // flat coordinates
  Point2 label_at;    // where its number is written
  std::string label;  // "12"
};

struct PlateItem {
  std::vector<ItemPiece> pieces;
  Polygons2 mesh_area;  // the fabric laid at the pause, flat coordinates (empty: none)
  std::string label;    // "S3 · chain A · teeth 12–20", written by the item in the layout
  int style = 0;        // colour group in the layout (the chain of a StructCurve segment)

  // Every outline point and then every mesh-area point: what must fit on the plate.
  std::vector<Point2> extent() const {
    std::vector<Point2> points;
    for (const auto& piece : pieces)
      for (const auto& polygon : piece.outline)
        points.insert(points.end(), polygon.begin(), polygon.end());
    for (const auto& polygon : mesh_area)
      points.insert(points.end(), polygon.begin(), polygon.end());
    return points;
  }
};

}  // namespace zipfab::geometry
