// TriangleMesh: an indexed triangle mesh in mm (welded vertices, outward-facing CCW triangles).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

// Vertex indices, counter-clockwise seen from outside the solid.
using Triangle = std::array<std::uint32_t, 3>;

class TriangleMesh {
 public:
  TriangleMesh() = default;
  explicit TriangleMesh(std::string source) : source_(std::move(source)) {}

  std::uint32_t add_vertex(const Vec3& vertex);
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
  void reserve(std::size_t vertices, std::size_t triangles);

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  std::size_t vertex_count() const { return vertices_.size(); }
  std::size_t triangle_count() const { return triangles_.size(); }
  bool empty() const { return triangles_.empty(); }

  // Where the mesh came from (a file path), named in error messages.
  const std::string& source() const { return source_; }
  void set_source(std::string source) { source_ = std::move(source); }

  BoundingBox3 bounding_box() const;  // of the vertices used by triangles; all zero when empty
  double signed_volume() const;       // mm³; negative for an inside-out (flipped) mesh
  void translate(double dx, double dy, double dz);
  void flip();                             // reverses every triangle's orientation
  void append(const TriangleMesh& other);  // adds other's vertices and triangles (no welding)

 private:
  std::vector<Vec3> vertices_;
  std::vector<Triangle> triangles_;
  std::string source_;
};

}  // namespace zipfab::geometry
