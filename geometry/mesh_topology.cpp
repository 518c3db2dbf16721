#include "geometry/mesh_topology.hpp"

namespace zipfab::geometry {

MeshTopology::MeshTopology(const TriangleMesh& mesh) {
  const auto& triangles = mesh.triangles();
  const std::size_t vertex_count = mesh.vertex_count();
  const std::size_t triangle_count = triangles.size();
  neighbours_.assign(triangle_count * 3, none);

  // Triangles around each vertex, in compressed rows.
  std::vector<std::uint32_t> start(vertex_count + 1, 0);
  for (const auto& tri : triangles)
    for (auto v : tri) ++start[v + 1];
  for (std::size_t i = 0; i < vertex_count; ++i) start[i + 1] += start[i];
  std::vector<std::uint32_t> around(start.back());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t t = 0; t < triangle_count; ++t)
      for (auto v : triangles[t]) around[fill[v]++] = t;
  }

  for (std::uint32_t t = 0; t < triangle_count; ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k];
      const std::uint32_t b = tri[(k + 1) % 3];
      if (a == b) continue;          // a degenerate triangle; reported by the mesh check
      std::int32_t opposite = none;  // a triangle with edge b -> a
      int others = 0;                // triangles other than t using the edge in any direction
      bool same_direction = false;
      std::uint32_t lowest = t;
      for (std::uint32_t i = start[a]; i < start[a + 1]; ++i) {
        const std::uint32_t s = around[i];
        if (s == t) continue;
        const auto& other = triangles[s];
        for (int j = 0; j < 3; ++j) {
          const std::uint32_t p = other[j];
          const std::uint32_t q = other[(j + 1) % 3];
          if (p == b && q == a) {
            ++others;
            opposite = static_cast<std::int32_t>(s);
            lowest = std::min(lowest, s);
          } else if (p == a && q == b) {
            ++others;
            same_direction = true;
            lowest = std::min(lowest, s);
          }
        }
      }
      // Count each undirected edge once: from its lowest-numbered triangle.
      const bool counting = lowest == t;
      if (others == 0) {
        ++boundary_edges_;  // half-edges of a boundary are all distinct edges
        if (first_boundary_ == none) first_boundary_ = static_cast<std::int32_t>(t);
      } else if (others > 1) {
        if (counting) ++non_manifold_edges_;
        if (first_non_manifold_ == none) first_non_manifold_ = static_cast<std::int32_t>(t);
      } else if (same_direction) {
        if (counting) ++inconsistent_edges_;
        if (first_inconsistent_ == none) first_inconsistent_ = static_cast<std::int32_t>(t);
      } else {
        neighbours_[t * 3 + k] = opposite;
      }
    }
  }
}

}  // namespace zipfab::geometry
