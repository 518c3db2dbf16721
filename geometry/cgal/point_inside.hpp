// PointInside: which side of a closed triangle mesh points lie on (CGAL's Side_of_triangle_mesh
// over an AABB tree built once), for probing a built part: a bore, a wall, a stop.
#pragma once

#include <memory>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class PointInside {
 public:
  enum class Side { inside, outside, boundary };

  // `solid` must be closed (after welding coincident points); throws std::invalid_argument if not.
  explicit PointInside(const TriangleMesh& solid);
  ~PointInside();
  PointInside(PointInside&&) noexcept;
  PointInside& operator=(PointInside&&) noexcept;

  Side side(const Vec3& point_mm) const;
  bool inside(const Vec3& point_mm) const { return side(point_mm) == Side::inside; }
  bool outside(const Vec3& point_mm) const { return side(point_mm) == Side::outside; }

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace zipfab::geometry
