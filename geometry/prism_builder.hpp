// PrismBuilder: closed triangle shells of 2D profiles extruded through a thickness, placed flat
// on the bed or mapped into 3D by a frame field.
#pragma once

#include <functional>

#include "geometry/polygon_ops.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class PrismBuilder {
 public:
  // Maps a profile point at height w (0 = bottom face) to space.
  using Map = std::function<Vec3(Point2, double)>;

  // Adds one closed shell per outer contour of `polygons` (any orientation mix; they are
  // normalised with a union first), from w0 to w1, outward-facing.
  static void add(TriangleMesh& mesh, const Polygons2& polygons, double w0, double w1,
                  const Map& map);
  static void add_flat(TriangleMesh& mesh, const Polygons2& polygons, double z0, double z1);
};

}  // namespace zipfab::geometry
