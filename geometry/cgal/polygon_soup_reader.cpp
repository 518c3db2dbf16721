// One of the few translation units that include CGAL (geometry/CMakeLists.txt): its OBJ reader.
#include "geometry/cgal/polygon_soup_reader.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <fmt/format.h>

#include <fstream>
#include <vector>

#include "geometry/mesh_check.hpp"
#include "geometry/soup_builder.hpp"

namespace zipfab::geometry {

TriangleMesh PolygonSoupReader::read_obj(const std::string& path) {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  try {
    std::ifstream in(path);
    ok = in && CGAL::IO::read_OBJ(in, points, polygons);
  } catch (const std::exception&) {
    ok = false;  // a malformed number; the message below says it
  }
  if (!ok || points.empty() || polygons.empty())
    throw MeshError(
        fmt::format("{}: not a readable OBJ mesh (no points and facets could be read)", path));
  SoupBuilder soup(path);
  soup.reserve(points.size(), polygons.size());
  for (const auto& p : points) soup.add_point(p.x(), p.y(), p.z());
  // CGAL lets an index one past the last point, and 0, through: the builder checks each.
  for (std::size_t f = 0; f < polygons.size(); ++f) soup.add_polygon(polygons[f], f + 1);
  return soup.take();
}

}  // namespace zipfab::geometry
