// BedFit: the smallest box (by area) a set of flat points takes when turned to one of its hull's
// edge directions, and whether it fits a bed (or a sheet).
#pragma once

#include <vector>

#include "geometry/polygon_ops.hpp"

namespace zipfab::geometry {

// The usable area of a bed or sheet: its size minus its margins.
struct BedArea {
  double width = 0;
  double depth = 0;
};

// Points turned to fit: rotate by `angle` about the origin, the result's box is
// `width` × `depth`.
struct Fit {
  bool fits = false;
  double angle = 0;
  double width = 0, depth = 0;
};

class BedFit {
 public:
  // The smallest box among the hull-edge directions that fit the area; fits = false when none
  // does.
  static Fit fit(const std::vector<Point2>& points, BedArea bed);
  static std::vector<Point2> convex_hull(std::vector<Point2> points);
};

}  // namespace zipfab::geometry
