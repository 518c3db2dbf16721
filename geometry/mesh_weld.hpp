// MeshWeld: merges the vertices of a triangle soup that lie within a tolerance of each other
// (float noise from an exporter, a cos/sin seam), the first step of a repair.
#pragma once

#include <cstddef>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class MeshWeld {
 public:
  // The tolerance for a mesh: 1e-4 of its bounding-box diagonal, at most `at_most_mm` (the
  // setting, 0.01 mm by default: far below a nozzle's resolution, far above a float's
  // round-off at printer scale, and small against the part so that no feature collapses).
  static double tolerance_mm(const TriangleMesh& mesh, double at_most_mm);

  // Vertices closer than `tolerance_mm` (per axis cells, then Euclidean) become the first of
  // them; triangles keep their order and orientation. `merged` gets how many vertices went.
  static TriangleMesh weld(const TriangleMesh& mesh, double tolerance_mm, std::size_t* merged);
};

}  // namespace zipfab::geometry
