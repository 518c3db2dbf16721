#include "tests/integration/defective_parts.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "geometry/stl_writer.hpp"

namespace zipfab::test {

using geometry::TriangleMesh;
using geometry::Vec3;

namespace {

constexpr int segments = 96;
constexpr double outer_mm = 20, inner_mm = 12, height_mm = 6;

void add_facet(TriangleMesh& soup, const Vec3& a, const Vec3& b, const Vec3& c) {
  const auto i = soup.add_vertex(a);
  soup.add_vertex(b);
  soup.add_vertex(c);
  soup.add_triangle(i, i + 1, i + 2);
}

Vec3 corner(const TriangleMesh& soup, std::size_t facet, int k) {
  return soup.vertices()[soup.triangles()[facet][k]];
}

}  // namespace

TriangleMesh ring_soup(bool seam_exact) {
  TriangleMesh soup("ring");
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments;
    const double a1 =
        seam_exact && i + 1 == segments ? 0 : 2 * std::numbers::pi * (i + 1) / segments;
    auto at = [](double radius, double angle, double z) {
      return Vec3{radius * std::cos(angle), radius * std::sin(angle), z};
    };
    const Vec3 o00 = at(outer_mm, a0, 0), o10 = at(outer_mm, a1, 0);
    const Vec3 o01 = at(outer_mm, a0, height_mm), o11 = at(outer_mm, a1, height_mm);
    const Vec3 i00 = at(inner_mm, a0, 0), i10 = at(inner_mm, a1, 0);
    const Vec3 i01 = at(inner_mm, a0, height_mm), i11 = at(inner_mm, a1, height_mm);
    add_facet(soup, o00, o10, o11);  // outer wall, facing out
    add_facet(soup, o00, o11, o01);
    add_facet(soup, i00, i11, i10);  // inner wall, facing the axis
    add_facet(soup, i00, i01, i11);
    add_facet(soup, o01, o11, i11);  // top, facing up
    add_facet(soup, o01, i11, i01);
    add_facet(soup, o00, i10, o10);  // bottom, facing down
    add_facet(soup, o00, i00, i10);
  }
  return soup;
}

double ring_volume_mm3() {
  const double polygon = 0.5 * segments * std::sin(2 * std::numbers::pi / segments);
  return polygon * (outer_mm * outer_mm - inner_mm * inner_mm) * height_mm;
}

TriangleMesh jittered(const TriangleMesh& soup, double amplitude_mm) {
  TriangleMesh out(soup.source());
  std::uint64_t state = 0x2545F4914F6CDD1Dull;
  auto next = [&state, amplitude_mm] {  // xorshift: the same noise on every run
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return amplitude_mm * (static_cast<double>(state % 2000001) / 1000000.0 - 1);
  };
  for (std::size_t f = 0; f < soup.triangle_count(); ++f) {
    std::array<Vec3, 3> p;
    for (int k = 0; k < 3; ++k) {
      p[k] = corner(soup, f, k);
      p[k].x += next();
      p[k].y += next();
      p[k].z += next();
    }
    add_facet(out, p[0], p[1], p[2]);
  }
  return out;
}

TriangleMesh reversed(const TriangleMesh& soup, int first, int step, int count) {
  TriangleMesh out(soup.source());
  for (std::size_t f = 0; f < soup.triangle_count(); ++f) {
    const int i = static_cast<int>(f);
    const bool flip = i >= first && (i - first) % step == 0 && (i - first) / step < count;
    if (flip)
      add_facet(out, corner(soup, f, 0), corner(soup, f, 2), corner(soup, f, 1));
    else
      add_facet(out, corner(soup, f, 0), corner(soup, f, 1), corner(soup, f, 2));
  }
  return out;
}

TriangleMesh duplicated(const TriangleMesh& soup, int count) {
  TriangleMesh out = soup;
  for (int f = 0; f < count; ++f)
    add_facet(out, corner(soup, f, 0), corner(soup, f, 1), corner(soup, f, 2));
  return out;
}

TriangleMesh with_degenerate(const TriangleMesh& soup) {
  TriangleMesh out = soup;
  // The ring's outer edge at angle 0, (20, 0, 0) to (20, 0, 6): its midpoint is exact in float.
  const Vec3 a = corner(soup, 1, 0), b = corner(soup, 1, 2);
  add_facet(out, a, a, b);
  add_facet(out, a, {(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2}, b);
  return out;
}

TriangleMesh without(const TriangleMesh& soup, int first, int count) {
  TriangleMesh out(soup.source());
  for (std::size_t f = 0; f < soup.triangle_count(); ++f) {
    const int i = static_cast<int>(f);
    if (i >= first && i < first + count) continue;
    add_facet(out, corner(soup, f, 0), corner(soup, f, 1), corner(soup, f, 2));
  }
  return out;
}

TriangleMesh box_soup(double x0, double y0, double z0, double sx, double sy, double sz,
                      bool inward) {
  TriangleMesh soup("box");
  auto v = [&](int i) {
    return Vec3{x0 + ((i & 1) ? sx : 0), y0 + ((i & 2) ? sy : 0), z0 + ((i & 4) ? sz : 0)};
  };
  // Vertex i has x from bit 0, y from bit 1, z from bit 2; counter-clockwise from outside.
  const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                            {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces) {
    if (inward)
      add_facet(soup, v(f[0]), v(f[2]), v(f[1]));
    else
      add_facet(soup, v(f[0]), v(f[1]), v(f[2]));
  }
  return soup;
}

void write_stl(const TriangleMesh& soup, const std::filesystem::path& path) {
  geometry::StlWriter::write_binary(soup, path.string());
}

}  // namespace zipfab::test
