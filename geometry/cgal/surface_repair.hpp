// SurfaceRepair: the part of the mesh repair that needs a surface's connectivity, on CGAL's
// Polygon Mesh Processing: consistent orientation of the soup, stitching, hole filling, each body
// facing out, and the self-intersection check.
#pragma once

#include <cstddef>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

struct SurfaceRepairResult {
  TriangleMesh mesh;                  // closed, oriented, every outermost body facing out
  std::size_t reoriented_facets = 0;  // reversed, to agree with neighbours or to face out
  std::size_t stitched_edges = 0;     // border edge pairs joined
  std::size_t holes_filled = 0;
  std::size_t hole_facets = 0;
  bool self_intersecting = false;
};

class SurfaceRepair {
 public:
  // `soup` is welded and has no degenerate or duplicate facets (MeshRepair does that first).
  // A body inside another keeps the orientation the file gave it relative to its container (a
  // cavity stays a cavity, an overlapping body stays a body: the slicer takes the union); an
  // outermost body that faces in is turned out, with what it contains. Throws MeshError, naming
  // soup.source(), for what cannot be repaired safely: a hole whose perimeter exceeds
  // `max_hole_perimeter_mm` or has more than 1000 edges, non-manifold edges that leave the
  // surface open, a hole CGAL cannot fill, a soup CGAL's preconditions refuse.
  static SurfaceRepairResult repair(const TriangleMesh& soup, double max_hole_perimeter_mm);

 private:
  static SurfaceRepairResult repair_soup(const TriangleMesh& soup, double max_hole_perimeter_mm);
};

}  // namespace zipfab::geometry
