// One of the few translation units that include CGAL (geometry/CMakeLists.txt compiles them in
// their own object library).
#include "geometry/cgal/point_inside.hpp"

#include <CGAL/Side_of_triangle_mesh.h>

#include <optional>
#include <stdexcept>
#include <utility>

#include "geometry/cgal/welded_surface.hpp"

namespace zipfab::geometry {

namespace {

using Side_of = CGAL::Side_of_triangle_mesh<cgal::Surface, cgal::Kernel>;

cgal::Surface closed_surface(const TriangleMesh& mesh) {
  std::optional<cgal::Surface> surface = cgal::welded_surface(mesh);
  if (!surface || !CGAL::is_closed(*surface))
    throw std::invalid_argument("PointInside: the mesh is not a closed surface");
  return std::move(*surface);
}

}  // namespace

// The surface, then the query object with its tree over it: the tree refers to the surface, which
// therefore stays put (the Tree lives on the heap, and moving a PointInside moves the pointer).
struct PointInside::Tree {
  explicit Tree(const TriangleMesh& mesh) : surface(closed_surface(mesh)), side_of(surface) {}
  cgal::Surface surface;
  Side_of side_of;
};

PointInside::PointInside(const TriangleMesh& solid) : tree_(std::make_unique<Tree>(solid)) {}
PointInside::~PointInside() = default;
PointInside::PointInside(PointInside&&) noexcept = default;
PointInside& PointInside::operator=(PointInside&&) noexcept = default;

PointInside::Side PointInside::side(const Vec3& point_mm) const {
  switch (tree_->side_of(cgal::Point(point_mm.x, point_mm.y, point_mm.z))) {
    case CGAL::ON_BOUNDED_SIDE:
      return Side::inside;
    case CGAL::ON_UNBOUNDED_SIDE:
      return Side::outside;
    default:
      return Side::boundary;
  }
}

}  // namespace zipfab::geometry
