// MeshSolid: what CGAL's polygon mesh processing finds about a triangle mesh as a solid (closed,
// self-intersecting, bounding a volume, its volume and pieces), behind zipfab's own types.
#pragma once

#include <cstddef>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

struct SolidReport {
  bool is_polygon_mesh = false;    // the triangles form an oriented 2-manifold (after welding)
  bool closed = false;             // every edge borders two triangles
  bool self_intersecting = false;  // two triangles that are not neighbours meet
  bool bounds_volume = false;      // closed, outward-facing and not self-intersecting
  std::size_t components = 0;      // connected pieces
  double volume_mm3 = 0;           // signed (negative when inside out); 0 unless closed
};

class MeshSolid {
 public:
  // Welds coincident points first (a TriangleMesh may hold one vertex per facet corner).
  static SolidReport inspect(const TriangleMesh& mesh);
};

}  // namespace zipfab::geometry
