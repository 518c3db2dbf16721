// Small mesh generators for the geometry tests (boxes, tessellated plates, odd meshes).
#pragma once

#include <filesystem>
#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::test {

// An axis-aligned box, 8 vertices and 12 outward-facing triangles.
TriangleMesh box(double x0, double y0, double z0, double sx, double sy, double sz);
inline TriangleMesh box(double sx, double sy, double sz) {
  return box(0, 0, 0, sx, sy, sz);
}

// A box whose faces are split into an nx × ny × nz grid of quads (two triangles each).
TriangleMesh tessellated_box(double sx, double sy, double sz, int nx, int ny, int nz);

// A curved strip (an arc-shaped tooth): radii inner .. inner + width, from angle 0 to sweep_deg
// about the origin, `segments` facets along the arc.
TriangleMesh arc_strip(double inner, double width, double sweep_deg, double height, int segments);

// A fresh temporary directory for one test, removed by the caller (or left in /tmp).
std::filesystem::path temp_dir(const std::string& name);

}  // namespace zipfab::geometry::test
