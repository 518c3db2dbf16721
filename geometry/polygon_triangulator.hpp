// PolygonTriangulator: triangles covering a polygon with holes (ear clipping, holes bridged in),
// for the caps of extruded teeth.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "geometry/polygon_ops.hpp"

namespace zipfab::geometry {

class PolygonTriangulator {
 public:
  // `outer` counter-clockwise, `holes` clockwise, all simple and disjoint (as Clipper returns
  // them). Triangles index the points in the order outer, then each hole; counter-clockwise.
  static std::vector<std::array<std::uint32_t, 3>> triangulate(const Polygon2& outer,
                                                               const std::vector<Polygon2>& holes);
};

}  // namespace zipfab::geometry
