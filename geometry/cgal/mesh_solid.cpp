// One of the few translation units that include CGAL: it is compiled in its own object library
// (geometry/CMakeLists.txt) so that CGAL's -frounding-math and compile time stay here.
#include "geometry/cgal/mesh_solid.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <vector>

namespace zipfab::geometry {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;
namespace pmp = CGAL::Polygon_mesh_processing;

}  // namespace

SolidReport MeshSolid::inspect(const TriangleMesh& mesh) {
  SolidReport report;
  std::vector<Point> points;
  points.reserve(mesh.vertex_count());
  for (const auto& v : mesh.vertices()) points.emplace_back(v.x, v.y, v.z);
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(mesh.triangle_count());
  for (const auto& t : mesh.triangles()) triangles.push_back({t[0], t[1], t[2]});
  pmp::merge_duplicate_points_in_polygon_soup(points, triangles);
  if (triangles.empty() || !pmp::is_polygon_soup_a_polygon_mesh(triangles)) return report;
  report.is_polygon_mesh = true;

  Surface surface;
  pmp::polygon_soup_to_polygon_mesh(points, triangles, surface);
  report.closed = CGAL::is_closed(surface);
  report.self_intersecting = pmp::does_self_intersect(surface);
  auto component = surface.add_property_map<Surface::Face_index, std::size_t>("f:component").first;
  report.components = pmp::connected_components(surface, component);
  if (report.closed) {
    report.volume_mm3 = pmp::volume(surface);
    report.bounds_volume = !report.self_intersecting && pmp::does_bound_a_volume(surface) &&
                           pmp::is_outward_oriented(surface);
  }
  return report;
}

}  // namespace zipfab::geometry
