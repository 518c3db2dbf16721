#include "geometry/travel_area.hpp"

#include <algorithm>

namespace zipfab::geometry {

namespace {
double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}
}  // namespace

TravelArea::TravelArea(const Island& outline) {
  for (const auto& ring : outline) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Point2 a = to_point(ring[i]);
      const Point2 b = to_point(ring[(i + 1) % ring.size()]);
      edges_.push_back(
          {a, b, std::min(a.x, b.x), std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y)});
    }
  }
}

bool TravelArea::contains_point(const Point2& p) const {
  // Even-odd over every ring: inside the contour and outside its holes.
  bool inside = false;
  for (const auto& edge : edges_) {
    if ((edge.a.y > p.y) != (edge.b.y > p.y)) {
      const double x = edge.a.x + (p.y - edge.a.y) * (edge.b.x - edge.a.x) / (edge.b.y - edge.a.y);
      if (x > p.x) inside = !inside;
    }
  }
  return inside;
}

bool TravelArea::contains_segment(const Point2& a, const Point2& b) const {
  if (edges_.empty() || !contains_point(a) || !contains_point(b)) return false;
  const double min_x = std::min(a.x, b.x), max_x = std::max(a.x, b.x);
  const double min_y = std::min(a.y, b.y), max_y = std::max(a.y, b.y);
  for (const auto& edge : edges_) {
    if (edge.max_x < min_x || edge.min_x > max_x || edge.max_y < min_y || edge.min_y > max_y)
      continue;
    const double d1 = cross(a, b, edge.a), d2 = cross(a, b, edge.b);
    const double d3 = cross(edge.a, edge.b, a), d4 = cross(edge.a, edge.b, b);
    // Proper crossing, or touching: both count as leaving the area.
    if (((d1 <= 0 && d2 >= 0) || (d1 >= 0 && d2 <= 0)) &&
        ((d3 <= 0 && d4 >= 0) || (d3 >= 0 && d4 <= 0)))
      return false;
  }
  return true;
}

}  // namespace zipfab::geometry
