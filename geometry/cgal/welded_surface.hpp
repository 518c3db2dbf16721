// welded_surface: a TriangleMesh as a CGAL Surface_mesh, its coincident points welded first (a
// TriangleMesh may hold one vertex per facet corner, as STL has it). For geometry/cgal/*.cpp
// only: unlike the other headers here, it names CGAL's types.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/input_error.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::cgal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;

// Empty when the welded triangles are none, or not an oriented 2-manifold.
inline std::optional<Surface> welded_surface(const TriangleMesh& mesh) {
  namespace pmp = CGAL::Polygon_mesh_processing;
  std::vector<Point> points;
  points.reserve(mesh.vertex_count());
  for (const auto& v : mesh.vertices()) points.emplace_back(v.x, v.y, v.z);
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(mesh.triangle_count());
  for (const auto& t : mesh.triangles()) triangles.push_back({t[0], t[1], t[2]});
  pmp::merge_duplicate_points_in_polygon_soup(points, triangles);
  if (triangles.empty() || !pmp::is_polygon_soup_a_polygon_mesh(triangles)) return std::nullopt;
  Surface surface;
  pmp::polygon_soup_to_polygon_mesh(points, triangles, surface);
  return surface;
}

// The mesh's name for messages: its source file, else "the mesh".
inline std::string mesh_name(const TriangleMesh& mesh) {
  return mesh.source().empty() ? std::string("the mesh") : mesh.source();
}

// The same, or an InputError naming the mesh that is not a surface.
inline Surface welded_surface_or_throw(const TriangleMesh& mesh) {
  if (mesh.triangle_count() == 0) throw InputError(mesh_name(mesh) + ": the mesh has no triangles");
  std::optional<Surface> surface = welded_surface(mesh);
  if (!surface)
    throw InputError(mesh_name(mesh) +
                     ": the triangles do not form an oriented surface (a non-manifold edge or "
                     "vertex, or neighbours facing opposite ways); repair the mesh first");
  return std::move(*surface);
}

}  // namespace zipfab::geometry::cgal
