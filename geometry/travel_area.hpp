// TravelArea: an island's outline, asked whether a straight travel stays over the part.
#pragma once

#include <vector>

#include "geometry/clipper_units.hpp"

namespace zipfab::geometry {

class TravelArea {
 public:
  explicit TravelArea(const Island& outline);

  // True when the segment from a to b lies inside the outline (inside the contour, outside
  // every hole) and crosses none of its edges. Touching an edge counts as leaving.
  bool contains_segment(const Point2& a, const Point2& b) const;
  bool contains_point(const Point2& p) const;

 private:
  struct Edge {
    Point2 a, b;
    double min_x, max_x, min_y, max_y;
  };
  std::vector<Edge> edges_;
};

}  // namespace zipfab::geometry
