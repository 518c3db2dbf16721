// MeshRepair on meshes built in the test: exact counts per fix, the volume kept,
// orientation per body (a cavity stays a cavity), and the refusals.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "geometry/mesh_check.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/mesh_weld.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

RepairedMesh repaired(const TriangleMesh& mesh, RepairOptions options = {}) {
  auto result = MeshRepair::repair(mesh, options);
  EXPECT_TRUE(MeshRepair::sound(result.mesh)) << result.report.summary();
  return result;
}

std::string refusal(const TriangleMesh& mesh, RepairOptions options = {}) {
  try {
    MeshRepair::repair(mesh, options);
  } catch (const MeshError& error) {
    return error.what();
  }
  return "";
}

TEST(MeshRepair, ASoundMeshComesBackUnchanged) {
  const auto mesh = test::tessellated_box(20, 10, 3, 4, 3, 2);
  const auto result = repaired(mesh);
  EXPECT_FALSE(result.report.changed());
  EXPECT_EQ(result.report.summary(), "");
  EXPECT_EQ(result.mesh.triangles(), mesh.triangles());
}

TEST(MeshRepair, WeldsCornersWithinTheToleranceOnly) {
  const auto clean = test::tessellated_box(20, 10, 3, 4, 3, 2);
  // One vertex per corner, each with float noise far below the tolerance (1e-4 × 22.6 mm).
  TriangleMesh soup("noisy");
  std::uint32_t n = 0;
  for (const auto& t : clean.triangles()) {
    std::array<std::uint32_t, 3> corner{};
    for (int k = 0; k < 3; ++k) {
      Vec3 v = clean.vertices()[t[k]];
      v.x += static_cast<double>((++n * 7919) % 11) * 1e-7 - 5e-7;
      corner[k] = soup.add_vertex(v);
    }
    soup.add_triangle(corner[0], corner[1], corner[2]);
  }
  const auto result = repaired(soup);
  EXPECT_EQ(result.report.welded_vertices, soup.vertex_count() - clean.vertex_count());
  EXPECT_EQ(result.mesh.vertex_count(), clean.vertex_count());
  EXPECT_NEAR(result.mesh.signed_volume(), 600, 1e-3);
  EXPECT_NEAR(result.report.weld_tolerance_mm, 1e-4 * std::sqrt(400 + 100 + 9), 1e-9);
  EXPECT_EQ(result.report.summary(), fmt::format("repaired: welded {} vertices",
                                                 soup.vertex_count() - clean.vertex_count()));

  // Two boxes 0.05 mm apart stay two: the tolerance is 0.01 mm at most.
  auto two = test::box(0, 0, 0, 10, 10, 10);
  two.append(test::box(10.05, 0, 0, 10, 10, 10));
  EXPECT_EQ(MeshWeld::weld(two, MeshWeld::tolerance_mm(two, 0.01), nullptr).vertex_count(), 16u);
}

// Far from the origin the weld's grid cells reach 1e11: their hash overflowed a signed product
// (fuzz_mesh_reader, UBSan). A box there, one facet reversed so the full repair runs.
TEST(MeshRepair, FarCoordinatesWeldWithoutOverflow) {
  const auto box = test::box(1e9, -1e9, 0, 20, 10, 3);
  TriangleMesh mesh(box.source());
  for (const auto& v : box.vertices()) mesh.add_vertex(v);
  for (std::size_t t = 0; t < box.triangle_count(); ++t) {
    const auto& tri = box.triangles()[t];
    mesh.add_triangle(tri[0], t == 0 ? tri[2] : tri[1], t == 0 ? tri[1] : tri[2]);
  }
  const auto result = repaired(mesh);
  EXPECT_EQ(result.report.reoriented_facets, 1u);
  EXPECT_NEAR(result.mesh.signed_volume(), 600, 1);
}

TEST(MeshRepair, ReversedFacetsAreTurnedToAgreeWithTheirNeighbours) {
  auto mesh = test::tessellated_box(20, 10, 3, 4, 3, 2);
  TriangleMesh broken(mesh.source());
  for (const auto& v : mesh.vertices()) broken.add_vertex(v);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const auto& tri = mesh.triangles()[t];
    if (t == 5 || t == 17 || t == 30 || t == 41)
      broken.add_triangle(tri[0], tri[2], tri[1]);
    else
      broken.add_triangle(tri[0], tri[1], tri[2]);
  }
  const auto result = repaired(broken);
  EXPECT_EQ(result.report.reoriented_facets, 4u);
  EXPECT_NEAR(result.mesh.signed_volume(), 600, 1e-9);
}

TEST(MeshRepair, AnInsideOutMeshIsTurnedOut) {
  auto mesh = test::tessellated_box(20, 10, 3, 4, 3, 2);
  mesh.flip();
  const auto result = repaired(mesh);
  EXPECT_EQ(result.report.reoriented_facets, mesh.triangle_count());
  EXPECT_NEAR(result.mesh.signed_volume(), 600, 1e-9);
}

TEST(MeshRepair, DuplicateAndDegenerateFacetsAreRemoved) {
  auto mesh = test::box(20, 10, 3);
  for (int t = 0; t < 10; ++t) {
    const auto tri = mesh.triangles()[t];
    mesh.add_triangle(tri[0], tri[1], tri[2]);
  }
  const auto mid = mesh.add_vertex({10, 0, 0});  // on the edge from (0,0,0) to (20,0,0)
  mesh.add_triangle(0, mid, 1);
  mesh.add_triangle(2, 2, 3);
  const auto result = repaired(mesh);
  EXPECT_EQ(result.report.duplicate_facets, 10u);
  EXPECT_EQ(result.report.degenerate_facets, 2u);
  EXPECT_EQ(result.mesh.triangle_count(), 12u);
  EXPECT_EQ(result.report.summary(),
            "repaired: removed 2 degenerate facets, removed 10 duplicate facets");
}

TEST(MeshRepair, SmallHolesAreFilledAndLargeOnesRefused) {
  const auto mesh = test::tessellated_box(20, 10, 3, 8, 4, 2);
  TriangleMesh holed(mesh.source());
  for (const auto& v : mesh.vertices()) holed.add_vertex(v);
  for (std::size_t t = 1; t < mesh.triangle_count(); ++t) {
    const auto& tri = mesh.triangles()[t];
    holed.add_triangle(tri[0], tri[1], tri[2]);
  }
  const auto result = repaired(holed);
  EXPECT_EQ(result.report.holes_filled, 1u);
  EXPECT_GE(result.report.hole_facets, 1u);
  EXPECT_NEAR(result.mesh.signed_volume(), 600, 0.6);  // the patch is faired, nearly flat

  RepairOptions tight;
  tight.max_hole_perimeter_mm = 1;
  const auto message = refusal(holed, tight);
  EXPECT_NE(message.find("open mesh: a hole of "), std::string::npos) << message;
  EXPECT_NE(message.find("larger than repair_max_hole_perimeter (1 mm); 1 hole in all"),
            std::string::npos)
      << message;
}

TEST(MeshRepair, OuterBodiesFaceOutAndNestedOnesKeepTheirSense) {
  // A cube with a cavity, written inside out, one outer facet the right way round: the cube
  // is turned out with its cavity (the cavity stays one).
  auto outer = test::box(0, 0, 0, 30, 30, 30);
  outer.flip();
  auto cavity = test::box(10, 10, 10, 10, 10, 10);
  TriangleMesh hollow = outer;
  hollow.append(cavity);
  const auto result = repaired(hollow);
  EXPECT_EQ(result.report.reoriented_facets, 24u);
  EXPECT_NEAR(result.mesh.signed_volume(), 27000 - 1000, 1e-6);

  // A body inside another, both facing out (a union the file meant): left as it is.
  TriangleMesh nested = test::box(0, 0, 0, 30, 30, 30);
  auto inner = test::box(10, 10, 10, 10, 10, 10);
  nested.append(inner);
  // A third body with one facet the wrong way round: the full repair runs, and turns only it.
  const auto loose = test::box(40, 0, 0, 10, 10, 10);
  const auto base = static_cast<std::uint32_t>(nested.vertex_count());
  for (const auto& v : loose.vertices()) nested.add_vertex(v);
  for (std::size_t t = 0; t < loose.triangle_count(); ++t) {
    const auto& tri = loose.triangles()[t];
    if (t == 0)
      nested.add_triangle(base + tri[0], base + tri[2], base + tri[1]);
    else
      nested.add_triangle(base + tri[0], base + tri[1], base + tri[2]);
  }
  const auto kept = repaired(nested);
  EXPECT_EQ(kept.report.reoriented_facets, 1u);
  EXPECT_NEAR(kept.mesh.signed_volume(), 27000 + 1000 + 1000, 1e-6);
}

TEST(MeshRepair, StrictChangesNothing) {
  auto mesh = test::box(20, 10, 3);
  mesh.flip();
  RepairOptions strict;
  strict.repair = false;
  const auto result = MeshRepair::repair(mesh, strict);
  EXPECT_LT(result.mesh.signed_volume(), 0);
  EXPECT_FALSE(result.report.changed());
}

TEST(MeshRepair, AllDegenerateIsRefused) {
  TriangleMesh mesh("flat.stl");
  mesh.add_vertex({0, 0, 0});
  mesh.add_vertex({1, 0, 0});
  mesh.add_vertex({2, 0, 0});
  mesh.add_triangle(0, 1, 2);
  EXPECT_EQ(refusal(mesh), "flat.stl: degenerate mesh: all 1 facets have zero area");
}

}  // namespace
}  // namespace zipfab::geometry
