// One of the few translation units that include CGAL (see geometry/CMakeLists.txt).
#include "geometry/cgal/mesh_sections.hpp"

#include <CGAL/Polygon_mesh_slicer.h>

#include <array>
#include <cmath>
#include <list>
#include <string>

#include "core/input_error.hpp"
#include "geometry/cgal/welded_surface.hpp"

namespace zipfab::geometry {

namespace {

using cgal::Kernel;
using cgal::Point;
using cgal::Surface;

}  // namespace

std::vector<std::vector<Vec3>> section_polylines(const TriangleMesh& mesh, Vec3 point_mm,
                                                 Vec3 normal) {
  const double length = std::sqrt(normal.x * normal.x + normal.y * normal.y + normal.z * normal.z);
  if (!(std::isfinite(length) && length > 0))
    throw InputError(cgal::mesh_name(mesh) + ": a section plane needs a finite, non-zero normal");
  const Surface surface = cgal::welded_surface_or_throw(mesh);
  const Kernel::Plane_3 plane(Point(point_mm.x, point_mm.y, point_mm.z),
                              Kernel::Vector_3(normal.x, normal.y, normal.z));
  CGAL::Polygon_mesh_slicer<Surface, Kernel> slicer(surface);
  std::list<std::vector<Point>> pieces;
  slicer(plane, std::back_inserter(pieces));

  std::vector<std::vector<Vec3>> contours;
  for (const std::vector<Point>& piece : pieces) {
    // The slicer closes a contour by repeating its first point; an open piece ends elsewhere.
    if (piece.size() < 4 || piece.front() != piece.back()) continue;
    std::vector<Vec3> contour;
    contour.reserve(piece.size() - 1);
    for (std::size_t k = 0; k + 1 < piece.size(); ++k)
      contour.push_back({piece[k].x(), piece[k].y(), piece[k].z()});
    contours.push_back(std::move(contour));
  }
  return contours;
}

}  // namespace zipfab::geometry
