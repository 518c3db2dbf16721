// One of the few translation units that include CGAL (geometry/CMakeLists.txt): its readers of
// OBJ, OFF and PLY.
#include "geometry/cgal/polygon_soup_reader.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "geometry/mesh_check.hpp"

namespace zipfab::geometry {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

bool read_soup(const std::string& path, const std::string& format, std::vector<Point>& points,
               std::vector<std::vector<std::size_t>>& polygons) {
  // Binary PLY needs a binary stream; OBJ and OFF are text.
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  if (format == "obj") return CGAL::IO::read_OBJ(in, points, polygons);
  if (format == "off") return CGAL::IO::read_OFF(in, points, polygons);
  return CGAL::IO::read_PLY(in, points, polygons);
}

}  // namespace

TriangleMesh PolygonSoupReader::read(const std::string& path, const std::string& format) {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  try {
    ok = read_soup(path, format, points, polygons);
  } catch (const std::exception&) {
    ok = false;  // CGAL's readers throw on some malformed numbers; the message below says it
  }
  if (!ok || points.empty() || polygons.empty())
    throw MeshError(fmt::format("{}: not a readable {} mesh (no points and facets could be read)",
                                path,
                                format == "obj"   ? "OBJ"
                                : format == "off" ? "OFF"
                                                  : "PLY"));
  TriangleMesh mesh(path);
  mesh.reserve(points.size(), polygons.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw MeshError(fmt::format("{}: point {} is not a finite number", path, i + 1));
    mesh.add_vertex({p.x(), p.y(), p.z()});
  }
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& polygon = polygons[f];
    if (polygon.size() < 3)
      throw MeshError(fmt::format("{}: facet {} has {} corner{}, a facet needs three", path, f + 1,
                                  polygon.size(), polygon.size() == 1 ? "" : "s"));
    for (const std::size_t corner : polygon)
      if (corner >= points.size())
        throw MeshError(fmt::format("{}: facet {} names point {}, the file has {} points", path,
                                    f + 1, corner + 1, points.size()));
    // A fan: exact for the convex polygons exporters write (quads of a CAD tessellation).
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      mesh.add_triangle(static_cast<std::uint32_t>(polygon[0]),
                        static_cast<std::uint32_t>(polygon[k]),
                        static_cast<std::uint32_t>(polygon[k + 1]));
  }
  return mesh;
}

}  // namespace zipfab::geometry
