#include "geometry/mesh_weld.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace zipfab::geometry {

namespace {

struct CellHash {
  // In unsigned arithmetic, which wraps: cells reach ±1e15, and a signed product overflowed
  // (found by fuzz_mesh_reader under UBSan).
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };
    return static_cast<std::size_t>(u(c[0]) * 73856093u ^ u(c[1]) * 19349663u ^
                                    u(c[2]) * 83492791u);
  }
};

// Union-find with path halving: chains of near points (a–b, b–c) end in one vertex.
std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

}  // namespace

double MeshWeld::tolerance_mm(const TriangleMesh& mesh, double at_most_mm) {
  const auto box = mesh.bounding_box();
  const double dx = box.max_x - box.min_x, dy = box.max_y - box.min_y, dz = box.max_z - box.min_z;
  return std::min(1e-4 * std::sqrt(dx * dx + dy * dy + dz * dz), at_most_mm);
}

TriangleMesh MeshWeld::weld(const TriangleMesh& mesh, double tolerance_mm, std::size_t* merged) {
  const auto& vertices = mesh.vertices();
  const auto n = static_cast<std::uint32_t>(vertices.size());
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  if (tolerance_mm > 0) {
    // Cells as large as the tolerance: a near neighbour is in one of the 27 around a vertex.
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, CellHash> cells;
    cells.reserve(n);
    const double squared = tolerance_mm * tolerance_mm;
    auto cell_of = [&](const Vec3& v) {
      return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(v.x / tolerance_mm)),
                                         static_cast<std::int64_t>(std::floor(v.y / tolerance_mm)),
                                         static_cast<std::int64_t>(std::floor(v.z / tolerance_mm))};
    };
    for (std::uint32_t i = 0; i < n; ++i) {
      const Vec3& v = vertices[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) ||
          std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}) / tolerance_mm > 1e15)
        continue;  // not weldable; the check after the repair names it
      const auto c = cell_of(v);
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == cells.end()) continue;
            for (std::uint32_t j : it->second) {
              const Vec3& w = vertices[j];
              const double ex = v.x - w.x, ey = v.y - w.y, ez = v.z - w.z;
              if (ex * ex + ey * ey + ez * ez > squared) continue;
              const auto a = find(parent, i), b = find(parent, j);
              if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the first one stays
            }
          }
      cells[c].push_back(i);
    }
  }
  // The used vertices, renumbered in order of first use.
  TriangleMesh out(mesh.source());
  std::vector<std::uint32_t> index(n, UINT32_MAX);
  std::size_t used = 0;
  std::vector<bool> seen(n, false);
  for (const auto& tri : mesh.triangles()) {
    std::array<std::uint32_t, 3> mapped{};
    for (int k = 0; k < 3; ++k) {
      if (!seen[tri[k]]) {
        seen[tri[k]] = true;
        ++used;
      }
      const auto root = find(parent, tri[k]);
      if (index[root] == UINT32_MAX) index[root] = out.add_vertex(vertices[root]);
      mapped[k] = index[root];
    }
    out.add_triangle(mapped[0], mapped[1], mapped[2]);
  }
  if (merged) *merged = used - out.vertex_count();
  return out;
}

}  // namespace zipfab::geometry
