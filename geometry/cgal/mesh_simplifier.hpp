// simplify_to_vertices: Garland–Heckbert edge-collapse simplification of a closed triangle mesh
// down to a target vertex count (spec 001 §2.3), the start of an automatic wire scaffold.
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

struct SimplifiedMesh {
  std::vector<Vec3> vertices_mm;
  std::vector<std::pair<int, int>> edges;     // each mesh edge once, smaller index first
  std::vector<std::array<int, 3>> triangles;  // the faces the edges bound, outward CCW
};

// Welds coincident points, then collapses edges by the Garland–Heckbert plane quadrics (CGAL
// GarlandHeckbert_plane_policies) until at most `target_vertices` remain or no edge can be
// collapsed without breaking the surface (a closed mesh cannot go under 4 vertices). Throws
// zipfab::InputError "<mesh source>: ..." for an empty, non-manifold or open mesh, or a target
// under 4.
SimplifiedMesh simplify_to_vertices(const TriangleMesh& mesh, std::size_t target_vertices);

}  // namespace zipfab::geometry
