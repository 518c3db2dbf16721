// The scaffold of a mesh (spec 001 §2.1–2.3): Garland–Heckbert simplification of a subdivided cube
// and a real model, the automatic scaffold and where it fails, rings on a cylinder's cross sections
// linked with least twist, and the checks on explicit nodes and edges.
#include "geometry/wire_scaffold/scaffold_builder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>

#include "core/input_error.hpp"
#include "geometry/cgal/mesh_sections.hpp"
#include "geometry/cgal/mesh_simplifier.hpp"
#include "geometry/stl_reader.hpp"
#include "geometry/vec3_ops.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
// A sample model shipped with PrusaSlicer; the test that uses it is skipped where it is absent.
const char* const kBunnyPath = "/usr/share/PrusaSlicer/shapes/bunny.stl";

// A closed cylinder about z, radius_mm and height_mm, `segments` facets around, `rings` + 1 rings
// of vertices, ring k turned by k × twist_deg (a tessellation whose start rotates).
TriangleMesh cylinder(double radius_mm, double height_mm, int segments, int rings,
                      double twist_deg) {
  TriangleMesh mesh("cylinder.stl");
  auto at = [&](int ring, int k) {
    return static_cast<std::uint32_t>(ring * segments + k % segments);
  };
  for (int ring = 0; ring <= rings; ++ring)
    for (int k = 0; k < segments; ++k) {
      const double angle = 2 * kPi * k / segments + ring * twist_deg * kPi / 180;
      mesh.add_vertex(
          {radius_mm * std::cos(angle), radius_mm * std::sin(angle), height_mm * ring / rings});
    }
  for (int ring = 0; ring < rings; ++ring)
    for (int k = 0; k < segments; ++k) {
      mesh.add_triangle(at(ring, k), at(ring, k + 1), at(ring + 1, k + 1));
      mesh.add_triangle(at(ring, k), at(ring + 1, k + 1), at(ring + 1, k));
    }
  const std::uint32_t bottom = mesh.add_vertex({0, 0, 0});
  const std::uint32_t top = mesh.add_vertex({0, 0, height_mm});
  for (int k = 0; k < segments; ++k) {
    mesh.add_triangle(bottom, at(0, k + 1), at(0, k));
    mesh.add_triangle(top, at(rings, k), at(rings, k + 1));
  }
  return mesh;
}

// Every edge bounds a triangle of the result, every triangle edge is listed, and the closed surface
// keeps V − E + F = 2 (a sphere's).
void expect_consistent(const SimplifiedMesh& s) {
  std::set<std::pair<int, int>> from_triangles;
  for (const auto& t : s.triangles)
    for (int c = 0; c < 3; ++c)
      from_triangles.insert({std::min(t[c], t[(c + 1) % 3]), std::max(t[c], t[(c + 1) % 3])});
  const std::set<std::pair<int, int>> listed(s.edges.begin(), s.edges.end());
  EXPECT_EQ(listed.size(), s.edges.size()) << "an edge is listed twice";
  EXPECT_EQ(listed, from_triangles);
  EXPECT_EQ(static_cast<long>(s.vertices_mm.size()) - static_cast<long>(s.edges.size()) +
                static_cast<long>(s.triangles.size()),
            2);
}

double timed_ms(const std::function<void()>& run) {
  const auto start = std::chrono::steady_clock::now();
  run();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

TEST(MeshSimplifier, SubdividedCubeKeepsItsEightCorners) {
  const TriangleMesh cube = test::tessellated_box(150, 150, 150, 6, 6, 6);
  SimplifiedMesh s;
  const double ms = timed_ms([&] { s = simplify_to_vertices(cube, 8); });
  RecordProperty("simplify_ms", std::to_string(ms));
  std::printf("cube %zu vertices -> %zu vertices, %zu edges in %.1f ms\n", cube.vertex_count(),
              s.vertices_mm.size(), s.edges.size(), ms);
  ASSERT_LE(s.vertices_mm.size(), 8u);
  expect_consistent(s);
  for (double x : {0.0, 150.0})
    for (double y : {0.0, 150.0})
      for (double z : {0.0, 150.0}) {
        double nearest_mm = 1e9;
        for (const Vec3& v : s.vertices_mm)
          nearest_mm = std::min(nearest_mm, norm(v - Vec3{x, y, z}));
        EXPECT_LT(nearest_mm, 1.0) << "corner (" << x << ", " << y << ", " << z << ")";
      }
}

TEST(MeshSimplifier, RealModelReachesTheTarget) {
  if (!std::filesystem::exists(kBunnyPath)) GTEST_SKIP() << kBunnyPath << " is not installed";
  const TriangleMesh bunny = StlReader::read(kBunnyPath);
  SimplifiedMesh s;
  const double ms = timed_ms([&] { s = simplify_to_vertices(bunny, 8); });
  std::printf("bunny %zu vertices -> %zu vertices, %zu edges in %.1f ms\n", bunny.vertex_count(),
              s.vertices_mm.size(), s.edges.size(), ms);
  EXPECT_LE(s.vertices_mm.size(), 8u);
  EXPECT_GE(s.vertices_mm.size(), 4u);
  expect_consistent(s);
}

TEST(MeshSimplifier, RejectsAnOpenMesh) {
  TriangleMesh open("open.stl");
  open.add_vertex({0, 0, 0});
  open.add_vertex({10, 0, 0});
  open.add_vertex({0, 10, 0});
  open.add_triangle(0, 1, 2);
  try {
    simplify_to_vertices(open, 8);
    FAIL() << "an open mesh was simplified";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("open.stl: the mesh is not closed"));
  }
}

TEST(ScaffoldAuto, SubdividedCubeMeetsTheRules) {
  const TriangleMesh cube = test::tessellated_box(150, 150, 150, 6, 6, 6);
  const ScaffoldRules rules;
  const FrameModel scaffold = scaffold_auto(cube, 8, rules);
  EXPECT_LE(scaffold.nodes_mm.size(), 8u);
  EXPECT_GE(scaffold.rods.size(), 12u);
  EXPECT_TRUE(rule_violations(scaffold, rules).empty());
  EXPECT_TRUE(scaffold.supports.empty());
}

TEST(ScaffoldAuto, TooSmallForThirtyMillimetreRodsFailsWhereItBreaks) {
  TriangleMesh tiny = test::tessellated_box(20, 20, 20, 4, 4, 4);
  tiny.set_source("tiny.stl");
  try {
    scaffold_auto(tiny, 8, ScaffoldRules{});
    FAIL() << "a 20 mm cube gave a scaffold of 30 mm rods";
  } catch (const InputError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr("tiny.stl: at 4 vertices the scaffold cannot keep the 30 mm minimum: rod "));
    EXPECT_THAT(e.what(), HasSubstr(" mm long"));
  }
}

// The angle between a rod and the z axis, in degrees.
double tilt_deg(const Vec3& rod) {
  return std::atan2(std::hypot(rod.x, rod.y), std::abs(rod.z)) * 180 / kPi;
}

TEST(MeshSections, CylinderCutIsOneCircle) {
  const auto contours = section_polylines(cylinder(50, 200, 64, 8, 0), {0, 0, 110}, {0, 0, 1});
  ASSERT_EQ(contours.size(), 1u);
  for (const Vec3& p : contours[0]) {
    EXPECT_NEAR(std::hypot(p.x, p.y), 50, 0.5);
    EXPECT_NEAR(p.z, 110, 1e-9);
  }
}

TEST(ScaffoldSections, ThreeRingsOfEightOnACylinder) {
  const TriangleMesh mesh = cylinder(50, 200, 64, 8, 0);
  const std::vector<SectionPlane> planes = {{{0, 0, 40}, {0, 0, 1}, 8, 0.0},
                                            {{0, 0, 110}, {0, 0, 1}, 8, {}},
                                            {{0, 0, 160}, {0, 0, 1}, 8, {}}};
  const FrameModel scaffold = scaffold_sections(mesh, planes, {1, 0, 0}, ScaffoldRules{});
  ASSERT_EQ(scaffold.nodes_mm.size(), 24u);
  ASSERT_EQ(scaffold.rods.size(), 8u * 3 + 8u * 2);
  for (std::size_t i = 0; i < scaffold.nodes_mm.size(); ++i) {
    const Vec3& p = scaffold.nodes_mm[i];
    EXPECT_NEAR(std::hypot(p.x, p.y), 50, 0.5) << "node " << i;
    EXPECT_NEAR(p.z, planes[i / 8].point_mm.z, 1e-9) << "node " << i;
  }
  EXPECT_NEAR(scaffold.nodes_mm[0].x, 50, 0.5);
  EXPECT_NEAR(scaffold.nodes_mm[0].y, 0, 0.05);
  // Uniform in θ: neighbours on a ring all the same chord apart, 2 r sin(π/8).
  for (int r = 0; r < 24; ++r) {
    const auto [a, b] = scaffold.rods[r];
    EXPECT_NEAR(norm(scaffold.nodes_mm[b] - scaffold.nodes_mm[a]), 100 * std::sin(kPi / 8), 0.5);
  }
  for (int r = 24; r < 40; ++r) {
    const auto [a, b] = scaffold.rods[r];
    EXPECT_EQ(b - a, 8) << "rung " << r << " links equal parameters";
    EXPECT_LT(tilt_deg(scaffold.nodes_mm[b] - scaffold.nodes_mm[a]), 1.0) << "rung " << r;
  }
}

// The tessellation turns 7° a ring, the first ring is sampled from φ = 10°, and the middle plane's
// normal points down (its contour runs the other way round): least twist still gives vertical
// rungs.
TEST(ScaffoldSections, TwistedInputStillLinksWithVerticalRungs) {
  const TriangleMesh mesh = cylinder(50, 200, 48, 8, 7);
  const std::vector<SectionPlane> planes = {{{0, 0, 40}, {0, 0, 1}, 8, 10.0},
                                            {{0, 0, 110}, {0, 0, -1}, 8, {}},
                                            {{0, 0, 185}, {0, 0, 1}, 8, {}}};
  const FrameModel scaffold = scaffold_sections(mesh, planes, {1, 0, 0}, ScaffoldRules{});
  ASSERT_EQ(scaffold.rods.size(), 40u);
  const Vec3& first = scaffold.nodes_mm[0];
  EXPECT_NEAR(std::atan2(first.y, first.x) * 180 / kPi, 10, 0.5);
  for (int r = 24; r < 40; ++r) {
    const auto [a, b] = scaffold.rods[r];
    EXPECT_LT(tilt_deg(scaffold.nodes_mm[b] - scaffold.nodes_mm[a]), 1.0) << "rung " << r;
  }
}

TEST(ScaffoldSections, PlaneMissingTheMeshIsNamed) {
  const std::vector<SectionPlane> planes = {{{0, 0, 40}, {0, 0, 1}, 8, {}},
                                            {{0, 0, 300}, {0, 0, 1}, 8, {}}};
  try {
    scaffold_sections(cylinder(50, 200, 32, 4, 0), planes, {1, 0, 0}, ScaffoldRules{});
    FAIL() << "a plane above the mesh gave a ring";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cylinder.stl: section 1 (the plane through (0, 0, 300) mm"));
  }
}

TEST(ScaffoldExplicit, BadIndexSelfLoopAndRepeatAreNamed) {
  const std::vector<Vec3> nodes = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};
  const ScaffoldRules rules;
  auto message = [&](const std::vector<std::pair<int, int>>& edges) {
    try {
      scaffold_explicit(nodes, edges, rules, "design.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(
      message({{0, 1}, {1, 7}}),
      HasSubstr(
          "design.yaml: edge 1 (nodes 1–7) names node 7, but the scaffold has 4 nodes (0..3)"));
  EXPECT_THAT(message({{0, -1}}), HasSubstr("edge 0 (nodes 0–-1) names node -1"));
  EXPECT_THAT(message({{2, 2}}), HasSubstr("design.yaml: edge 0 joins node 2 to itself"));
  EXPECT_THAT(message({{0, 1}, {1, 2}, {2, 1}}),
              HasSubstr("design.yaml: edge 2 (nodes 2–1) repeats edge 1 (nodes 1–2)"));
  const FrameModel tetra = scaffold_explicit(
      nodes, {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}, rules, "design.yaml");
  EXPECT_EQ(tetra.rods.size(), 6u);
  EXPECT_THAT(message({{0, 1}, {1, 2}}), HasSubstr("no error"));
  const std::vector<Vec3> close = {{0, 0, 0}, {20, 0, 0}};
  EXPECT_THROW(scaffold_explicit(close, {{0, 1}}, rules, "design.yaml"), InputError);
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold
