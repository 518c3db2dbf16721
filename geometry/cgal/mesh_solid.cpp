// One of the few translation units that include CGAL: it is compiled in its own object library
// (geometry/CMakeLists.txt) so that CGAL's -frounding-math and compile time stay here.
#include "geometry/cgal/mesh_solid.hpp"

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include "geometry/cgal/welded_surface.hpp"

namespace zipfab::geometry {

namespace pmp = CGAL::Polygon_mesh_processing;
using cgal::Surface;

SolidReport MeshSolid::inspect(const TriangleMesh& mesh) {
  SolidReport report;
  std::optional<Surface> welded = cgal::welded_surface(mesh);
  if (!welded) return report;
  report.is_polygon_mesh = true;
  Surface& surface = *welded;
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
