#include "geometry/soup_builder.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/mesh_check.hpp"

namespace zipfab::geometry {

void SoupBuilder::add_point(double x, double y, double z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
    throw MeshError(
        fmt::format("{}: point {} is not a finite number", path_, mesh_.vertex_count() + 1));
  mesh_.add_vertex({x, y, z});
}

void SoupBuilder::add_polygon(const std::vector<std::size_t>& corners, std::size_t number) {
  if (corners.size() < 3)
    throw MeshError(fmt::format("{}: facet {} has {} corner{}, a facet needs three", path_, number,
                                corners.size(), corners.size() == 1 ? "" : "s"));
  for (const std::size_t corner : corners)
    if (corner >= mesh_.vertex_count())
      throw MeshError(fmt::format("{}: facet {} names point {}, the file has {} points", path_,
                                  number, corner + 1, mesh_.vertex_count()));
  // A fan: exact for the convex polygons exporters write (quads of a CAD tessellation).
  for (std::size_t k = 1; k + 1 < corners.size(); ++k)
    mesh_.add_triangle(static_cast<std::uint32_t>(corners[0]),
                       static_cast<std::uint32_t>(corners[k]),
                       static_cast<std::uint32_t>(corners[k + 1]));
}

}  // namespace zipfab::geometry
