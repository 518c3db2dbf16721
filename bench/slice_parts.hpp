// The generated parts of bench/slice: a box, blocks on an arc, a 200k-triangle wavy plate and
// the same plate as an unwelded soup with float noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::bench {

using geometry::TriangleMesh;
using geometry::Vec3;

inline void add_quad(TriangleMesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                     std::uint32_t d) {
  mesh.add_triangle(a, b, c);
  mesh.add_triangle(a, c, d);
}

// A box sx × sy × sz standing on z = 0, centred on (cx, cy), its x axis turned by angle_rad.
inline void add_box(TriangleMesh& mesh, double cx, double cy, double angle_rad, double sx,
                    double sy, double sz) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  std::uint32_t v[8];
  for (int k = 0; k < 8; ++k) {  // corner k: bit 0 = +x, bit 1 = +y, bit 2 = top
    const double lx = (k & 1 ? 0.5 : -0.5) * sx;
    const double ly = (k & 2 ? 0.5 : -0.5) * sy;
    v[k] = mesh.add_vertex({cx + c * lx - s * ly, cy + s * lx + c * ly, k & 4 ? sz : 0.0});
  }
  // Counter-clockwise seen from outside.
  add_quad(mesh, v[0], v[2], v[3], v[1]);  // bottom
  add_quad(mesh, v[4], v[5], v[7], v[6]);  // top
  add_quad(mesh, v[0], v[1], v[5], v[4]);  // -y
  add_quad(mesh, v[2], v[6], v[7], v[3]);  // +y
  add_quad(mesh, v[0], v[4], v[6], v[2]);  // -x
  add_quad(mesh, v[1], v[3], v[7], v[5]);  // +x
}

inline void center_xy(TriangleMesh& mesh) {
  const auto box = mesh.bounding_box();
  mesh.translate(-(box.min_x + box.max_x) / 2, -(box.min_y + box.max_y) / 2, -box.min_z);
}

// Parts are centred on the XY origin: CuraEngine adds half the bed to STL coordinates.
inline TriangleMesh make_box() {
  TriangleMesh mesh("box");
  add_box(mesh, 0, 0, 0, 20, 10, 3);
  return mesh;
}

// 12 blocks 8 × 6 × 4 mm, long side along an arc of radius 40 mm, 15° apart: 10.5 mm pitch on
// the centre line, 1.7 mm gap at the inner corners, so no two blocks touch.
inline TriangleMesh make_arc() {
  TriangleMesh mesh("arc");
  constexpr int blocks = 12;
  constexpr double radius = 40, step = 15.0 * std::numbers::pi / 180.0;
  for (int i = 0; i < blocks; ++i) {
    const double a = (i - (blocks - 1) / 2.0) * step + std::numbers::pi / 2;
    add_box(mesh, radius * std::cos(a), radius * std::sin(a), a + std::numbers::pi / 2, 8, 6, 4);
  }
  center_xy(mesh);
  return mesh;
}

// The anchors' plate (../shared/anchors/README.md: 200,700 triangles): 150 × 150 mm, a flat
// bottom at z = 0 and a waving top z = 3 + 2·sin(x/10)·cos(y/10) (1 … 5 mm), both on the same
// regular grid of 223 × 223 squares (2 triangles each), joined by side walls through the grid's
// boundary vertices: closed, manifold, no T-junctions. 4·223² + 8·223 = 200,700 triangles. The
// 2 mm amplitude is what reproduces the anchors' CuraEngine and PrusaSlicer peak memory.
inline TriangleMesh make_plate() {
  TriangleMesh mesh("plate");
  constexpr std::uint32_t n = 223;
  constexpr double size = 150, half = size / 2;
  mesh.reserve(2 * (n + 1) * (n + 1), 4 * n * n + 8 * n);
  auto coord = [&](std::uint32_t i) { return -half + size * i / n; };
  auto top_z = [](double x, double y) { return 3.0 + 2.0 * std::sin(x / 10) * std::cos(y / 10); };
  for (std::uint32_t j = 0; j <= n; ++j)
    for (std::uint32_t i = 0; i <= n; ++i)
      mesh.add_vertex({coord(i), coord(j), top_z(coord(i), coord(j))});
  for (std::uint32_t j = 0; j <= n; ++j)
    for (std::uint32_t i = 0; i <= n; ++i) mesh.add_vertex({coord(i), coord(j), 0});
  auto top = [&](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
  auto bottom = [&](std::uint32_t i, std::uint32_t j) { return (n + 1) * (n + 1) + top(i, j); };
  for (std::uint32_t j = 0; j < n; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) {
      add_quad(mesh, top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1));  // facing up
      add_quad(mesh, bottom(i, j), bottom(i, j + 1), bottom(i + 1, j + 1), bottom(i + 1, j));
    }
  }
  // The boundary, counter-clockwise seen from above, as (i, j) grid points.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> loop;
  for (std::uint32_t i = 0; i < n; ++i) loop.emplace_back(i, 0);
  for (std::uint32_t j = 0; j < n; ++j) loop.emplace_back(n, j);
  for (std::uint32_t i = n; i > 0; --i) loop.emplace_back(i, n);
  for (std::uint32_t j = n; j > 0; --j) loop.emplace_back(0, j);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const auto [i0, j0] = loop[k];
    const auto [i1, j1] = loop[(k + 1) % loop.size()];
    add_quad(mesh, bottom(i0, j0), bottom(i1, j1), top(i1, j1), top(i0, j0));  // facing out
  }
  return mesh;
}

// The plate as an exporter with float noise writes it: every facet's corners its own, each moved
// by up to 2e-5 mm (a fixed sequence), so that nothing is shared until the repair welds it.
inline TriangleMesh make_noisy_plate() {
  const TriangleMesh plate = make_plate();
  TriangleMesh soup("noisy plate");
  soup.reserve(3 * plate.triangle_count(), plate.triangle_count());
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto noise = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return 2e-5 * (static_cast<double>(state % 2001) / 1000.0 - 1);
  };
  for (const auto& t : plate.triangles()) {
    std::uint32_t first = 0;
    for (int k = 0; k < 3; ++k) {
      Vec3 v = plate.vertices()[t[k]];
      v.x += noise();
      v.y += noise();
      const auto index = soup.add_vertex(v);
      if (k == 0) first = index;
    }
    soup.add_triangle(first, first + 1, first + 2);
  }
  return soup;
}

}  // namespace zipfab::bench
