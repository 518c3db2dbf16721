// MeshTopology: for every triangle edge, the triangle across it, plus the edge defects found.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class MeshTopology {
 public:
  static constexpr std::int32_t none = -1;

  // Edge k of triangle t runs from vertex tri[k] to tri[(k + 1) % 3]. Built from a
  // vertex -> triangles index (no hash of edges), so it is linear in the mesh size.
  explicit MeshTopology(const TriangleMesh& mesh);

  // The triangle sharing edge k of t (consistently oriented, exactly one), or `none`.
  std::int32_t neighbour(std::size_t triangle, int edge) const {
    return neighbours_[triangle * 3 + edge];
  }

  // Counts of undirected edges.
  std::size_t boundary_edges() const { return boundary_edges_; }          // used by one triangle
  std::size_t non_manifold_edges() const { return non_manifold_edges_; }  // by more than two
  std::size_t inconsistent_edges() const { return inconsistent_edges_; }  // two, same direction
  // A triangle touching the first defect of each kind (for messages), or `none`.
  std::int32_t first_boundary_triangle() const { return first_boundary_; }
  std::int32_t first_non_manifold_triangle() const { return first_non_manifold_; }
  std::int32_t first_inconsistent_triangle() const { return first_inconsistent_; }

 private:
  std::vector<std::int32_t> neighbours_;
  std::size_t boundary_edges_ = 0;
  std::size_t non_manifold_edges_ = 0;
  std::size_t inconsistent_edges_ = 0;
  std::int32_t first_boundary_ = none;
  std::int32_t first_non_manifold_ = none;
  std::int32_t first_inconsistent_ = none;
};

}  // namespace zipfab::geometry
