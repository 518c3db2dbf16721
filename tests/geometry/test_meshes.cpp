#include "tests/geometry/test_meshes.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <unistd.h>

namespace zipfab::geometry::test {

TriangleMesh box(double x0, double y0, double z0, double sx, double sy, double sz) {
  TriangleMesh mesh("box");
  for (int i = 0; i < 8; ++i)
    mesh.add_vertex({x0 + ((i & 1) ? sx : 0), y0 + ((i & 2) ? sy : 0), z0 + ((i & 4) ? sz : 0)});
  // Vertex i has x from bit 0, y from bit 1, z from bit 2; faces counter-clockwise from outside.
  const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                            {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces)
    mesh.add_triangle(static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                      static_cast<std::uint32_t>(f[2]));
  return mesh;
}

TriangleMesh tessellated_box(double sx, double sy, double sz, int nx, int ny, int nz) {
  TriangleMesh mesh("tessellated box");
  const std::array<int, 3> n{nx, ny, nz};
  const std::array<double, 3> size{sx, sy, sz};
  std::unordered_map<long long, std::uint32_t> index;
  auto vertex = [&](std::array<int, 3> g) {
    const long long key = (static_cast<long long>(g[0]) * (ny + 1) + g[1]) * (nz + 1) + g[2];
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const auto v =
        mesh.add_vertex({g[0] * size[0] / n[0], g[1] * size[1] / n[1], g[2] * size[2] / n[2]});
    index.emplace(key, v);
    return v;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // (u, w, axis) is right-handed
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n[u]; ++i) {
        for (int j = 0; j < n[w]; ++j) {
          std::array<std::array<int, 3>, 4> q;
          for (int c = 0; c < 4; ++c) {
            q[c][axis] = side * n[axis];
            q[c][u] = i + ((c == 1 || c == 2) ? 1 : 0);
            q[c][w] = j + ((c == 2 || c == 3) ? 1 : 0);
          }
          // Corners 0,1,2,3 run counter-clockwise seen from +axis; reverse on the low side.
          std::array<std::uint32_t, 4> v{vertex(q[0]), vertex(q[1]), vertex(q[2]), vertex(q[3])};
          if (side == 1) {
            mesh.add_triangle(v[0], v[1], v[2]);
            mesh.add_triangle(v[0], v[2], v[3]);
          } else {
            mesh.add_triangle(v[0], v[2], v[1]);
            mesh.add_triangle(v[0], v[3], v[2]);
          }
        }
      }
    }
  }
  return mesh;
}

TriangleMesh arc_strip(double inner, double width, double sweep_deg, double height, int segments) {
  TriangleMesh mesh("arc strip");
  const double outer = inner + width;
  // Per station i: bottom inner, bottom outer, top inner, top outer.
  for (int i = 0; i <= segments; ++i) {
    const double a = sweep_deg * std::numbers::pi / 180 * i / segments;
    const double c = std::cos(a), s = std::sin(a);
    mesh.add_vertex({inner * c, inner * s, 0});
    mesh.add_vertex({outer * c, outer * s, 0});
    mesh.add_vertex({inner * c, inner * s, height});
    mesh.add_vertex({outer * c, outer * s, height});
  }
  auto v = [](int i, int k) { return static_cast<std::uint32_t>(4 * i + k); };
  auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    mesh.add_triangle(a, b, c);
    mesh.add_triangle(a, c, d);
  };
  for (int i = 0; i < segments; ++i) {
    quad(v(i, 2), v(i, 3), v(i + 1, 3), v(i + 1, 2));  // top
    quad(v(i, 0), v(i + 1, 0), v(i + 1, 1), v(i, 1));  // bottom
    quad(v(i, 1), v(i + 1, 1), v(i + 1, 3), v(i, 3));  // outer side
    quad(v(i, 0), v(i, 2), v(i + 1, 2), v(i + 1, 0));  // inner side
  }
  quad(v(0, 0), v(0, 1), v(0, 3), v(0, 2));                              // start end
  quad(v(segments, 0), v(segments, 2), v(segments, 3), v(segments, 1));  // far end
  return mesh;
}

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("zipfab-geometry-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace zipfab::geometry::test
