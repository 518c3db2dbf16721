#include <gtest/gtest.h>

#include <cmath>

#include "geometry/mesh_slicer.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

double area_mm2(const ClipperLib::Paths& paths) {
  double area = 0;
  for (const auto& path : paths) area += ClipperLib::Area(path);
  return area / (units_per_mm * units_per_mm);
}

TEST(MeshSlicer, BoxCutIsOneCounterClockwiseRectangle) {
  const auto mesh = test::box(20, 10, 3);
  const MeshTopology topology(mesh);
  const auto paths = MeshSlicer(mesh, topology).slice_at(1.5, 100, 50);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].size(), 4u);
  EXPECT_TRUE(ClipperLib::Orientation(paths[0]));
  EXPECT_NEAR(area_mm2(paths), 200, 1e-9);
  for (const auto& p : paths[0]) {
    EXPECT_TRUE(p.X == to_units(100) || p.X == to_units(120));
    EXPECT_TRUE(p.Y == to_units(50) || p.Y == to_units(60));
  }
}

TEST(MeshSlicer, VerticesOnThePlaneCountAsAbove) {
  const auto mesh = test::box(20, 10, 3);
  const MeshTopology topology(mesh);
  const MeshSlicer slicer(mesh, topology);
  EXPECT_TRUE(slicer.slice_at(0.0).empty());               // the whole box is "above" its bottom
  EXPECT_NEAR(area_mm2(slicer.slice_at(3.0)), 200, 1e-9);  // its top vertices are "above" 3.0
  EXPECT_TRUE(slicer.slice_at(3.0001).empty());
}

TEST(MeshSlicer, TessellatedBoxWithVerticesOnEveryCut) {
  // Grid vertices at z = k × 0.3 sit exactly on planes; the result must still be one rectangle.
  const auto mesh = test::tessellated_box(150, 150, 3, 40, 40, 10);
  const MeshTopology topology(mesh);
  std::vector<double> heights;
  for (int k = 0; k <= 10; ++k) heights.push_back(k * 3.0 / 10);
  const auto cuts = MeshSlicer(mesh, topology).slice(heights);
  for (int k = 0; k <= 10; ++k) {
    if (k == 0) {
      EXPECT_TRUE(cuts[k].empty());
      continue;
    }
    ASSERT_EQ(cuts[k].size(), 1u) << "height " << heights[k];
    ASSERT_EQ(cuts[k][0].size(), 1u);
    EXPECT_EQ(cuts[k][0][0].size(), 4u);  // the collinear cut points are cleaned away
    EXPECT_NEAR(area_mm2(cuts[k][0]), 150.0 * 150.0, 1e-6);
  }
}

TEST(MeshSlicer, OverlappingBodiesAreUnitedWithHoles) {
  // A square frame of four overlapping bars: one island, one hole.
  auto mesh = test::box(0, 0, 0, 20, 5, 3);
  mesh.append(test::box(0, 15, 0, 20, 5, 3));
  mesh.append(test::box(0, 0, 0, 5, 20, 3));
  mesh.append(test::box(15, 0, 0, 5, 20, 3));
  const MeshTopology topology(mesh);
  const auto cuts = MeshSlicer(mesh, topology).slice({1.0, 2.0}, 10, 10);
  ASSERT_EQ(cuts.size(), 2u);
  for (const auto& islands : cuts) {
    ASSERT_EQ(islands.size(), 1u);
    ASSERT_EQ(islands[0].size(), 2u);
    EXPECT_TRUE(ClipperLib::Orientation(islands[0][0]));
    EXPECT_FALSE(ClipperLib::Orientation(islands[0][1]));
    EXPECT_NEAR(area_mm2(islands[0]), 400 - 100, 1e-9);
  }
}

TEST(MeshSlicer, SeparateBodiesAreSeparateIslands) {
  auto mesh = test::box(0, 0, 0, 5, 5, 3);
  mesh.append(test::box(10, 0, 0, 5, 5, 2));
  const MeshTopology topology(mesh);
  const auto cuts = MeshSlicer(mesh, topology).slice({2.5, 1.0});  // unsorted heights
  EXPECT_EQ(cuts[0].size(), 1u);
  EXPECT_EQ(cuts[1].size(), 2u);
}

}  // namespace
}  // namespace zipfab::geometry
