// MeshSolid (CGAL) against meshes whose answers are known, and against our own volume.
#include <gtest/gtest.h>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/polygon_ops.hpp"
#include "geometry/prism_builder.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

TEST(MeshSolid, APrismedRectangleIsOneClosedSolidOfItsVolume) {
  TriangleMesh mesh;
  PrismBuilder::add_flat(mesh, {poly::rectangle(0, 0, 20, 10)}, 0, 3);
  const auto report = MeshSolid::inspect(mesh);
  EXPECT_TRUE(report.is_polygon_mesh);
  EXPECT_TRUE(report.closed);
  EXPECT_FALSE(report.self_intersecting);
  EXPECT_TRUE(report.bounds_volume);
  EXPECT_EQ(report.components, 1u);
  EXPECT_NEAR(report.volume_mm3, 600, 1e-9);
}

TEST(MeshSolid, AnInsideOutBoxHasANegativeVolumeAndBoundsNothing) {
  TriangleMesh mesh = test::box(4, 5, 6);
  mesh.flip();
  const auto report = MeshSolid::inspect(mesh);
  EXPECT_TRUE(report.closed);
  EXPECT_NEAR(report.volume_mm3, -120, 1e-9);
  EXPECT_FALSE(report.bounds_volume);
}

TEST(MeshSolid, OverlappingBoxesIntersectAndAreTwoPieces) {
  TriangleMesh mesh = test::box(0, 0, 0, 10, 10, 10);
  mesh.append(test::box(5, 5, 5, 10, 10, 10));
  const auto report = MeshSolid::inspect(mesh);
  EXPECT_TRUE(report.closed);
  EXPECT_TRUE(report.self_intersecting);
  EXPECT_FALSE(report.bounds_volume);
  EXPECT_EQ(report.components, 2u);
}

TEST(MeshSolid, AMissingTriangleLeavesItOpen) {
  const TriangleMesh full = test::box(3, 3, 3);
  TriangleMesh open;
  for (const auto& v : full.vertices()) open.add_vertex(v);
  for (std::size_t k = 1; k < full.triangles().size(); ++k) {
    const auto& t = full.triangles()[k];
    open.add_triangle(t[0], t[1], t[2]);
  }
  const auto report = MeshSolid::inspect(open);
  EXPECT_TRUE(report.is_polygon_mesh);
  EXPECT_FALSE(report.closed);
  EXPECT_FALSE(report.bounds_volume);
  EXPECT_EQ(report.volume_mm3, 0);
}

TEST(MeshSolid, NothingIsNoSolid) {
  const auto report = MeshSolid::inspect(TriangleMesh{});
  EXPECT_FALSE(report.is_polygon_mesh);
  EXPECT_EQ(report.components, 0u);
}

}  // namespace
}  // namespace zipfab::geometry
