// PlaneFit: the least-squares plane through points (through their centroid, normal to the
// direction they spread least in) and how far the points stray from it.
#pragma once

#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

struct FittedPlane {
  Vec3 point;               // the centroid
  Vec3 normal;              // unit length
  double max_distance = 0;  // mm, the farthest point from the plane
  double rms_distance = 0;  // mm
};

class PlaneFit {
 public:
  // std::invalid_argument for fewer than three points or points on one line (no plane).
  static FittedPlane fit(const std::vector<Vec3>& points);
};

}  // namespace zipfab::geometry
