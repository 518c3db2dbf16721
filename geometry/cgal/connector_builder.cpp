// One of the few translation units that include CGAL (geometry/CMakeLists.txt compiles them in
// their own object library). The hub, sleeves, bores and digits are built as closed meshes in
// doubles, then combined by corefinement on exact constructions (below, why) and rounded back.
#include "geometry/cgal/connector_builder.hpp"

// GCC 12 finds a lazy exact predicate of CGAL 5.5 "maybe uninitialized" (-Werror), a false positive
// inside CGAL's headers: silenced for them alone.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry {

namespace {

// Exact constructions: a connector is several booleans in a row (hub, sleeves, digits, bores), each
// on the output of the last, and the sleeves of a symmetric node (a cube corner) meet along curves
// that the next sleeve crosses. With constructions rounded at every step CGAL does not promise an
// output free of self-intersections; with exact ones it does. We round once, at the end, and check
// the rounded mesh (about a third of the build's time).
using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;
namespace pmp = CGAL::Polygon_mesh_processing;
using wire_scaffold::ConnectorSpec;

// Builds tried, each with the parts' facets turned differently, before giving up.
constexpr int kAttempts = 4;

// The digits sink this far into the hub, below its facets (which lie inside the true sphere).
constexpr double kDigitSink_mm = 0.25;

// Any unit vector perpendicular to `a` (unit).
Vec3 perpendicular(const Vec3& a) {
  const Vec3 other = std::abs(a.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(a, other));
}

// A UV sphere about the origin, its poles on `axis`, `segments` around and `rings` pole to pole,
// its meridians turned by `azimuth`.
TriangleMesh sphere(double radius_mm, int segments, int rings, const Vec3& axis, double azimuth0) {
  const Vec3 e1 = perpendicular(axis);
  const Vec3 e2 = cross(axis, e1);
  TriangleMesh mesh;
  const std::uint32_t north = mesh.add_vertex(radius_mm * axis);
  for (int k = 1; k < rings; ++k) {
    const double polar = std::numbers::pi * k / rings;
    for (int j = 0; j < segments; ++j) {
      const double azimuth = azimuth0 + 2 * std::numbers::pi * j / segments;
      mesh.add_vertex(radius_mm *
                      (std::cos(polar) * axis + std::sin(polar) * std::cos(azimuth) * e1 +
                       std::sin(polar) * std::sin(azimuth) * e2));
    }
  }
  const std::uint32_t south = mesh.add_vertex(-radius_mm * axis);
  auto ring = [&](int k, int j) {
    return static_cast<std::uint32_t>(1 + (k - 1) * segments + (j % segments));
  };
  for (int j = 0; j < segments; ++j) {
    mesh.add_triangle(north, ring(1, j), ring(1, j + 1));
    for (int k = 1; k + 1 < rings; ++k) {
      mesh.add_triangle(ring(k, j), ring(k + 1, j), ring(k + 1, j + 1));
      mesh.add_triangle(ring(k, j), ring(k + 1, j + 1), ring(k, j + 1));
    }
    mesh.add_triangle(south, ring(rings - 1, j + 1), ring(rings - 1, j));
  }
  return mesh;
}

// A closed cylinder on the line through the origin along `axis` (unit), from `from_mm` to `to_mm`
// along it. `azimuth` turns its facets, so that those of different parts do not line up.
TriangleMesh cylinder(const Vec3& axis, double from_mm, double to_mm, double radius_mm,
                      int segments, double azimuth) {
  const Vec3 p = perpendicular(axis);
  const Vec3 q = cross(axis, p);
  TriangleMesh mesh;
  for (const double t : {from_mm, to_mm})
    for (int j = 0; j < segments; ++j) {
      const double a = azimuth + 2 * std::numbers::pi * j / segments;
      mesh.add_vertex(t * axis + radius_mm * (std::cos(a) * p + std::sin(a) * q));
    }
  const auto n = static_cast<std::uint32_t>(segments);
  const std::uint32_t bottom = mesh.add_vertex(from_mm * axis);
  const std::uint32_t top = mesh.add_vertex(to_mm * axis);
  for (std::uint32_t j = 0; j < n; ++j) {
    const std::uint32_t next = (j + 1) % n;
    mesh.add_triangle(bottom, next, j);
    mesh.add_triangle(top, n + j, n + next);
    mesh.add_triangle(j, next, n + next);
    mesh.add_triangle(j, n + next, n + j);
  }
  return mesh;
}

// Seven-segment digits on a grid of 3 × 5 cells (row 0 at the top): segment a..g as cells.
constexpr std::array<std::array<std::array<int, 2>, 3>, 7> kSegmentCells = {{
    {{{0, 0}, {1, 0}, {2, 0}}},  // a, top
    {{{2, 0}, {2, 1}, {2, 2}}},  // b, top right
    {{{2, 2}, {2, 3}, {2, 4}}},  // c, bottom right
    {{{0, 4}, {1, 4}, {2, 4}}},  // d, bottom
    {{{0, 2}, {0, 3}, {0, 4}}},  // e, bottom left
    {{{0, 0}, {0, 1}, {0, 2}}},  // f, top left
    {{{0, 2}, {1, 2}, {2, 2}}},  // g, middle
}};
// Bit s set: segment s (a = bit 0) is lit. No digit lights two cells that touch only at a corner,
// so each extruded digit is a 2-manifold.
constexpr std::array<unsigned, 10> kDigitSegments = {0x3F, 0x06, 0x5B, 0x4F, 0x66,
                                                     0x6D, 0x7D, 0x07, 0x7F, 0x6F};
constexpr int kDigitColumns = 3;
constexpr int kDigitRows = 5;

// The lit cells of `text`'s digits side by side, one empty column between two: [row][column].
std::vector<std::vector<bool>> digit_cells(const std::string& text) {
  const int columns = static_cast<int>(text.size()) * (kDigitColumns + 1) - 1;
  std::vector<std::vector<bool>> lit(kDigitRows, std::vector<bool>(columns, false));
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned segments = kDigitSegments[text[i] - '0'];
    for (std::size_t s = 0; s < kSegmentCells.size(); ++s)
      if (segments & (1u << s))
        for (const auto& [column, row] : kSegmentCells[s])
          lit[row][static_cast<int>(i) * (kDigitColumns + 1) + column] = true;
  }
  return lit;
}

// Where the number goes on the hub: a frame on the sphere at the spec's label direction, text up
// towards the up sleeve (upright once printed), and the cell size.
struct LabelFrame {
  Vec3 out, right, up;  // unit; right × up = out, so the text reads from outside
  double cell_mm = 0;
};

// The cells fill the cap free of sleeves and of the flat (seen from the centre) as far as they
// can, between 0.5 mm (a nozzle's line) and 1 mm.
LabelFrame label_frame(const ConnectorSpec& spec, int columns) {
  LabelFrame frame;
  frame.out = spec.label_direction;
  const Vec3 up_sleeve = spec.directions[spec.up_sleeve];
  const Vec3 up = up_sleeve - dot(up_sleeve, frame.out) * frame.out;
  frame.up = norm(up) > 1e-6 ? normalized(up) : perpendicular(frame.out);
  frame.right = cross(frame.up, frame.out);
  const double hub_mm = spec.hub_radius_mm();
  const double sleeve_cover = spec.sleeve_radius_mm() >= hub_mm
                                  ? std::numbers::pi / 2
                                  : std::asin(spec.sleeve_radius_mm() / hub_mm);
  double free_cap = std::numbers::pi / 3;
  for (const Vec3& a : spec.directions)
    free_cap =
        std::min(free_cap, std::acos(std::clamp(dot(a, frame.out), -1.0, 1.0)) - sleeve_cover);
  if (spec.has_flat())  // nor the cone the flat cuts off, at the digits' tops (1 mm out at most)
    free_cap =
        std::min(free_cap, std::acos(std::clamp(dot(spec.down_direction, frame.out), -1.0, 1.0)) -
                               std::acos(spec.flat_depth_mm / (hub_mm + 1)));
  free_cap = std::max(free_cap, std::numbers::pi / 36);
  const double half_diagonal_cells = std::hypot(columns / 2.0, kDigitRows / 2.0);
  const double fit_mm = 0.9 * hub_mm * std::tan(free_cap) / half_diagonal_cells;
  frame.cell_mm = std::min(std::clamp(fit_mm, 0.5, 1.0),
                           hub_mm * std::tan(std::numbers::pi / 3) / half_diagonal_cells);
  return frame;
}

// The digits of the node number as closed solids: the grid of cells laid on the tangent plane, each
// grid point pushed out radially to the hub's radius less the sink (bottom) or plus the emboss
// height (top). The bottoms stay inside the hub, so the union buries them.
TriangleMesh label(const ConnectorSpec& spec, double emboss_mm, double hub_deviation_mm) {
  const std::vector<std::vector<bool>> lit = digit_cells(std::to_string(spec.node));
  const int columns = static_cast<int>(lit.front().size());
  const LabelFrame frame = label_frame(spec, columns);
  const double hub_mm = spec.hub_radius_mm();
  const double radii_mm[2] = {hub_mm - hub_deviation_mm - kDigitSink_mm, hub_mm + emboss_mm};
  TriangleMesh mesh;
  std::vector<std::int64_t> index((columns + 1) * (kDigitRows + 1) * 2, -1);
  auto vertex = [&](int column, int row, int level) {
    std::int64_t& slot = index[(row * (columns + 1) + column) * 2 + level];
    if (slot < 0) {
      const double x_mm = (column - columns / 2.0) * frame.cell_mm;
      const double y_mm = (kDigitRows / 2.0 - row) * frame.cell_mm;
      const Vec3 towards = normalized(hub_mm * frame.out + x_mm * frame.right + y_mm * frame.up);
      slot = mesh.add_vertex(radii_mm[level] * towards);
    }
    return static_cast<std::uint32_t>(slot);
  };
  auto is_lit = [&](int row, int column) {
    return row >= 0 && row < kDigitRows && column >= 0 && column < columns && lit[row][column];
  };
  for (int row = 0; row < kDigitRows; ++row)
    for (int column = 0; column < columns; ++column) {
      if (!lit[row][column]) continue;
      // The cell's corners counter-clockwise seen from outside, and across each edge the cell whose
      // absence makes it a wall.
      const std::array<std::array<int, 2>, 4> corners = {
          {{column, row}, {column, row + 1}, {column + 1, row + 1}, {column + 1, row}}};
      const std::array<std::array<int, 2>, 4> across = {
          {{row, column - 1}, {row + 1, column}, {row, column + 1}, {row - 1, column}}};
      auto at = [&](int k, int level) { return vertex(corners[k][0], corners[k][1], level); };
      mesh.add_triangle(at(0, 1), at(1, 1), at(2, 1));
      mesh.add_triangle(at(0, 1), at(2, 1), at(3, 1));
      mesh.add_triangle(at(0, 0), at(2, 0), at(1, 0));
      mesh.add_triangle(at(0, 0), at(3, 0), at(2, 0));
      for (int k = 0; k < 4; ++k) {
        if (is_lit(across[k][0], across[k][1])) continue;
        const int next = (k + 1) % 4;
        mesh.add_triangle(at(k, 0), at(next, 0), at(next, 1));
        mesh.add_triangle(at(k, 0), at(next, 1), at(k, 1));
      }
    }
  return mesh;
}

Surface to_surface(const TriangleMesh& mesh) {
  Surface surface;
  std::vector<Surface::Vertex_index> vertices;
  vertices.reserve(mesh.vertex_count());
  for (const Vec3& v : mesh.vertices())
    vertices.push_back(surface.add_vertex(Point(v.x, v.y, v.z)));
  for (const Triangle& t : mesh.triangles())
    if (surface.add_face(vertices[t[0]], vertices[t[1]], vertices[t[2]]) == Surface::null_face())
      throw std::logic_error("connector: a part is not a 2-manifold");
  return surface;
}

// Collapses each point's chain of lazy constructions to its exact value: the next boolean then
// works on plain numbers, which keeps it fast and the memory flat.
void settle(Surface& surface) {
  for (const Surface::Vertex_index v : surface.vertices()) {
    const Point& p = surface.point(v);
    CGAL::exact(p);
  }
}

enum class Operation { unite, subtract };

void apply(Surface& solid, const TriangleMesh& part, Operation operation, const char* what,
           int node) {
  Surface other = to_surface(part);
  const bool ok = operation == Operation::unite
                      ? pmp::corefine_and_compute_union(solid, other, solid)
                      : pmp::corefine_and_compute_difference(solid, other, solid);
  if (!ok)
    throw std::runtime_error(
        fmt::format("connector of node {}: CGAL's corefinement failed on the {}", node, what));
  settle(solid);
}

TriangleMesh to_triangle_mesh(const Surface& surface) {
  TriangleMesh mesh;
  mesh.reserve(surface.number_of_vertices(), surface.number_of_faces());
  std::vector<std::uint32_t> index(surface.num_vertices(), 0);
  for (const Surface::Vertex_index v : surface.vertices()) {
    const Point& p = surface.point(v);
    index[v] =
        mesh.add_vertex({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  for (const Surface::Face_index f : surface.faces()) {
    std::array<std::uint32_t, 3> corners{};
    int k = 0;
    for (const Surface::Vertex_index v : CGAL::vertices_around_face(surface.halfedge(f), surface))
      if (k < 3) corners[k++] = index[v];
    mesh.add_triangle(corners[0], corners[1], corners[2]);
  }
  return mesh;
}

// The connector in exact arithmetic. Each attempt turns the facets of every part differently: parts
// that happen to line up (a sleeve's end cap through a ring of the hub) give points a hair apart,
// which rounding to doubles may merge.
Surface exact_connector(const ConnectorSpec& spec, const ConnectorBuildOptions& options,
                        int attempt) {
  const int n = options.segments;
  const int rings = (n / 2) | 1;  // odd: no ring on the plane of the up sleeve's end cap
  const double turn = 0.37 + 0.71 * attempt;
  // Poles inside the up sleeve, where their thin facets end up buried.
  Surface solid =
      to_surface(sphere(spec.hub_radius_mm(), n, rings, spec.directions[spec.up_sleeve], turn));
  for (std::size_t i = 0; i < spec.valence(); ++i)
    apply(solid,
          cylinder(spec.directions[i], 0, spec.sleeve_end_mm(), spec.sleeve_radius_mm(), n,
                   turn + 0.61 * static_cast<double>(i + 1)),
          Operation::unite, "sleeves", spec.node);
  if (options.emboss) {
    // How far the hub's facets lie inside the true sphere, at most (a facet's centre).
    const double deviation_mm = spec.hub_radius_mm() * (1 - std::cos(std::numbers::pi / n) *
                                                                std::cos(std::numbers::pi / rings));
    apply(solid, label(spec, options.emboss_mm, deviation_mm), Operation::unite, "digits",
          spec.node);
  }
  // The bores last, so that nothing is left in them; they are disjoint, so one mesh holds all.
  TriangleMesh bores;
  for (std::size_t i = 0; i < spec.valence(); ++i)
    bores.append(cylinder(spec.directions[i], spec.stop_radius_mm,
                          spec.sleeve_end_mm() + spec.wall_mm, spec.bore_radius_mm(), n,
                          turn + 0.43 + 0.61 * static_cast<double>(i)));
  apply(solid, bores, Operation::subtract, "bores", spec.node);
  if (spec.has_flat()) {
    // Everything beyond the flat, along down: a prism wider than the part (its polygon's
    // inscribed circle covers every sleeve) and deeper than it.
    const double reach = spec.sleeve_end_mm() + spec.sleeve_radius_mm() + 2;
    apply(solid,
          cylinder(spec.down_direction, spec.flat_depth_mm, spec.flat_depth_mm + reach,
                   reach / std::cos(std::numbers::pi / n), n, turn + 0.29),
          Operation::subtract, "flat", spec.node);
  }
  return solid;
}

// The exact solid in doubles, or nothing if rounding merged two points or left it no longer a
// solid (two facets crossing): MeshSolid's check, as every part of a design gets.
std::optional<TriangleMesh> rounded_solid(const Surface& exact) {
  TriangleMesh mesh = to_triangle_mesh(exact);
  std::vector<std::array<double, 3>> points;
  points.reserve(mesh.vertex_count());
  for (const Vec3& v : mesh.vertices()) points.push_back({v.x, v.y, v.z});
  std::sort(points.begin(), points.end());
  if (std::adjacent_find(points.begin(), points.end()) != points.end()) return std::nullopt;
  if (!MeshSolid::inspect(mesh).bounds_volume) return std::nullopt;
  return mesh;
}

// The same mesh whatever order corefinement visited the solid in (it walks sets ordered by
// address, so its output order follows the heap's layout, which the command line alone changes):
// vertices sorted by position, each triangle from its lowest vertex on, triangles sorted.
TriangleMesh in_canonical_order(const TriangleMesh& mesh) {
  const std::vector<Vec3>& vertices = mesh.vertices();
  std::vector<std::uint32_t> order(vertices.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 &p = vertices[a], &q = vertices[b];
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
  });
  std::vector<std::uint32_t> rank(vertices.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) rank[order[i]] = i;
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.triangle_count());
  for (const Triangle& t : mesh.triangles()) {
    Triangle r{rank[t[0]], rank[t[1]], rank[t[2]]};
    std::rotate(r.begin(), std::min_element(r.begin(), r.end()), r.end());
    triangles.push_back(r);
  }
  std::sort(triangles.begin(), triangles.end());
  TriangleMesh out(mesh.source());
  out.reserve(vertices.size(), triangles.size());
  for (std::uint32_t i : order) out.add_vertex(vertices[i]);
  for (const Triangle& t : triangles) out.add_triangle(t[0], t[1], t[2]);
  return out;
}

}  // namespace

TriangleMesh build_connector(const ConnectorSpec& spec, const ConnectorBuildOptions& options) {
  if (spec.valence() == 0 || spec.directions.size() != spec.valence() || spec.node < 0 ||
      spec.up_sleeve >= spec.valence() || options.segments < 8)
    throw std::invalid_argument(
        "build_connector: a spec not from connector_specs, or too few segments");
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    std::optional<TriangleMesh> mesh = rounded_solid(exact_connector(spec, options, attempt));
    if (mesh) return in_canonical_order(*mesh);
  }
  throw std::runtime_error(
      fmt::format("connector of node {}: rounding the exact solid to doubles broke it {} times",
                  spec.node, kAttempts));
}

TriangleMesh oriented_for_print(const TriangleMesh& connector, const ConnectorSpec& spec) {
  // The rotation taking a = −down to +Z (Rodrigues), or a half turn about X when a points
  // straight down.
  const Vec3 a = -normalized(spec.down_direction);
  const Vec3 z{0, 0, 1};
  std::array<Vec3, 3> rows = {Vec3{1, 0, 0}, Vec3{0, -1, 0}, Vec3{0, 0, -1}};
  if (dot(a, z) > -1 + 1e-12) {
    const Vec3 v = cross(a, z);
    const double k = 1 / (1 + dot(a, z));
    rows = {Vec3{1 - k * (v.y * v.y + v.z * v.z), -v.z + k * v.x * v.y, v.y + k * v.x * v.z},
            Vec3{v.z + k * v.x * v.y, 1 - k * (v.x * v.x + v.z * v.z), -v.x + k * v.y * v.z},
            Vec3{-v.y + k * v.x * v.z, v.x + k * v.y * v.z, 1 - k * (v.x * v.x + v.y * v.y)}};
  }
  TriangleMesh turned(connector.source());
  turned.reserve(connector.vertex_count(), connector.triangle_count());
  for (const Vec3& p : connector.vertices())
    turned.add_vertex({dot(rows[0], p), dot(rows[1], p), dot(rows[2], p)});
  for (const Triangle& t : connector.triangles()) turned.add_triangle(t[0], t[1], t[2]);
  if (!turned.empty()) turned.translate(0, 0, -turned.bounding_box().min_z);
  return turned;
}

}  // namespace zipfab::geometry
