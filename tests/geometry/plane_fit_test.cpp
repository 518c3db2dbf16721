// PlaneFit (Eigen): exact planes, a noisy one, and the cases without a plane.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/plane_fit.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry {
namespace {

TEST(PlaneFit, PointsOnATiltedPlaneGiveItsNormalAndCentroid) {
  // z = 0.5 x + 2: normal ∝ (-0.5, 0, 1).
  std::vector<Vec3> points;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) points.push_back({i * 10.0, j * 7.0, 0.5 * i * 10.0 + 2});
  const FittedPlane plane = PlaneFit::fit(points);
  const Vec3 expected = normalized(Vec3{-0.5, 0, 1});
  EXPECT_NEAR(std::abs(dot(plane.normal, expected)), 1, 1e-12);
  EXPECT_NEAR(norm(plane.normal), 1, 1e-12);
  EXPECT_NEAR(plane.point.x, 20, 1e-12);
  EXPECT_NEAR(plane.point.y, 10.5, 1e-12);
  EXPECT_NEAR(plane.point.z, 12, 1e-12);
  EXPECT_LT(plane.max_distance, 1e-9);
}

TEST(PlaneFit, OffsetsAlongTheNormalAreTheDistances) {
  // Four corners of a square at z 0 and two points ±0.25 above its centre: the plane stays z = 0.
  const std::vector<Vec3> points = {{0, 0, 0},  {10, 0, 0},   {10, 10, 0},
                                    {0, 10, 0}, {5, 5, 0.25}, {5, 5, -0.25}};
  const FittedPlane plane = PlaneFit::fit(points);
  EXPECT_NEAR(std::abs(plane.normal.z), 1, 1e-12);
  EXPECT_NEAR(plane.max_distance, 0.25, 1e-12);
  EXPECT_NEAR(plane.rms_distance, std::sqrt(2 * 0.0625 / 6), 1e-12);
}

TEST(PlaneFit, TooFewOrCollinearPointsHaveNoPlane) {
  EXPECT_THROW(PlaneFit::fit({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(PlaneFit::fit({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 5, 5}}), std::invalid_argument);
}

}  // namespace
}  // namespace zipfab::geometry
