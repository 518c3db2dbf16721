// SoupBuilder: collects a polygon file's points and polygons into a triangle soup, checking what
// a hostile file can get wrong (a point that is not finite, a polygon of fewer than three corners
// or naming a point the file does not have). Polygons are split into fans.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class SoupBuilder {
 public:
  explicit SoupBuilder(std::string path) : path_(std::move(path)), mesh_(path_) {}

  void reserve(std::size_t points, std::size_t polygons) { mesh_.reserve(points, polygons); }
  // Throws MeshError naming the file and the point (1-based) when a coordinate is not finite.
  void add_point(double x, double y, double z);
  // `number` is the polygon's 1-based number in the file, for the message.
  void add_polygon(const std::vector<std::size_t>& corners, std::size_t number);
  std::size_t points() const { return mesh_.vertex_count(); }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  std::string path_;
  TriangleMesh mesh_;
};

}  // namespace zipfab::geometry
