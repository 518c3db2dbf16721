#include "geometry/triangle_mesh.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace zipfab::geometry {

std::uint32_t TriangleMesh::add_vertex(const Vec3& vertex) {
  vertices_.push_back(vertex);
  return static_cast<std::uint32_t>(vertices_.size() - 1);
}

void TriangleMesh::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  const auto n = vertices_.size();
  if (a >= n || b >= n || c >= n)
    throw std::out_of_range("TriangleMesh: vertex index out of range");
  triangles_.push_back({a, b, c});
}

void TriangleMesh::reserve(std::size_t vertices, std::size_t triangles) {
  vertices_.reserve(vertices);
  triangles_.reserve(triangles);
}

BoundingBox3 TriangleMesh::bounding_box() const {
  BoundingBox3 box;
  if (triangles_.empty()) return box;
  constexpr double inf = std::numeric_limits<double>::infinity();
  box = {inf, inf, inf, -inf, -inf, -inf};
  // Only vertices referenced by triangles count: a stray vertex is not part of the solid.
  for (const auto& tri : triangles_) {
    for (auto index : tri) {
      const Vec3& v = vertices_[index];
      box.include(v.x, v.y, v.z);
    }
  }
  return box;
}

double TriangleMesh::signed_volume() const {
  // Sum of signed tetrahedra against a point near the mesh, which keeps the round-off small.
  if (triangles_.empty()) return 0;
  const Vec3 o = vertices_[triangles_.front()[0]];
  double six_volume = 0;
  for (const auto& tri : triangles_) {
    const Vec3& a = vertices_[tri[0]];
    const Vec3& b = vertices_[tri[1]];
    const Vec3& c = vertices_[tri[2]];
    const double ax = a.x - o.x, ay = a.y - o.y, az = a.z - o.z;
    const double bx = b.x - o.x, by = b.y - o.y, bz = b.z - o.z;
    const double cx = c.x - o.x, cy = c.y - o.y, cz = c.z - o.z;
    six_volume += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
  }
  return six_volume / 6.0;
}

void TriangleMesh::translate(double dx, double dy, double dz) {
  for (auto& v : vertices_) {
    v.x += dx;
    v.y += dy;
    v.z += dz;
  }
}

void TriangleMesh::flip() {
  for (auto& tri : triangles_) std::swap(tri[1], tri[2]);
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  vertices_.insert(vertices_.end(), other.vertices_.begin(), other.vertices_.end());
  triangles_.reserve(triangles_.size() + other.triangles_.size());
  for (const auto& tri : other.triangles_)
    triangles_.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
}

}  // namespace zipfab::geometry
