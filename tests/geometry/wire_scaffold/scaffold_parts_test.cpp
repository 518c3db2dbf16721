// The smaller parts of a wire_scaffold build: the clearance coupon and rod buckling.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/wire_scaffold/clearance_coupon.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/rod_buckling.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ClearanceCoupon, SevenBoresInFiveHundredthSteps) {
  const auto coupon = ClearanceCoupon::for_rod(3.175);
  ASSERT_EQ(coupon.clearances_mm.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(coupon.clearances_mm[k], 0.05 * k, 1e-12);
  EXPECT_DOUBLE_EQ(coupon.height_mm, 10);  // max(10, 2.5 d), the connectors' socket depth
  EXPECT_DOUBLE_EQ(coupon.wall_mm, 2);
  EXPECT_DOUBLE_EQ(ClearanceCoupon::for_rod(8).height_mm, 20);

  // The outline: one bar, its bores as holes whose areas are the 96-gons of d + c.
  const Polygons2 outline = coupon.outline();
  std::vector<double> hole_areas;
  int outers = 0;
  for (const auto& polygon : outline) {
    const double a = poly::area(Polygons2{polygon});
    if (a > 0)
      ++outers;
    else
      hole_areas.push_back(-a);
  }
  EXPECT_EQ(outers, 1);
  ASSERT_EQ(hole_areas.size(), 7u);
  std::sort(hole_areas.begin(), hole_areas.end());
  for (std::size_t k = 0; k < 7; ++k) {
    const double r = (3.175 + 0.05 * k) / 2;
    EXPECT_NEAR(hole_areas[k], 48 * r * r * std::sin(2 * kPi / 96), 1e-3) << k;
  }
  // Notches: 0 + 1 + … + 6 = 21 of them, each notch_mm wide and deep, taken off the bar.
  double holes = 0;
  for (double a : hole_areas) holes += a;
  const double notches = 21 * ClearanceCoupon::notch_mm * ClearanceCoupon::notch_mm;
  EXPECT_NEAR(poly::area(outline), coupon.length_mm * coupon.depth_mm - holes - notches, 1e-2);

  // The solid: closed, outward, one piece, its volume the outline's area times its height.
  const TriangleMesh mesh = coupon.mesh("coupon");
  const SolidReport report = MeshSolid::inspect(mesh);
  EXPECT_TRUE(report.bounds_volume);
  EXPECT_NEAR(report.volume_mm3, poly::area(outline) * coupon.height_mm, 1e-3);
  EXPECT_NEAR(mesh.bounding_box().max_z, 10, 1e-12);
}

TEST(RodBuckling, AColumnCarriesItsLoadAgainstEulersCriticalLoad) {
  FrameModel column;
  column.nodes_mm = {{0, 0, 0}, {0, 0, 200}};
  column.rods = {{0, 1}};
  column.section = test::steel_3175();
  column.supports = {{0, Support::fixed}};
  column.loads = {{1, {0, 0, -100}}};
  const auto solution = FrameSolver::solve(column, "column");
  const auto rods = RodBuckling::of(column, solution);
  ASSERT_EQ(rods.size(), 1u);
  EXPECT_NEAR(rods[0].compression_N, 100, 1e-9);
  const double critical = kPi * kPi * 200000 * column.section.I_mm4() / (200.0 * 200.0);
  EXPECT_NEAR(rods[0].critical_N, critical, 1e-9 * critical);
  EXPECT_NEAR(rods[0].ratio(), 100 / critical, 1e-12);

  column.loads = {{1, {0, 0, 100}}};  // pulled: nothing to buckle
  EXPECT_EQ(RodBuckling::of(column, FrameSolver::solve(column, "column"))[0].compression_N, 0);
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold
