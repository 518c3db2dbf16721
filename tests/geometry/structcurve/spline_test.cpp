#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/structcurve/bezier_spline.hpp"
#include "tests/geometry/structcurve/design_test_curves.hpp"

namespace zipfab::geometry::structcurve {
namespace {

double polyline_length(const BezierSpline& spline, int per_piece) {
  double length = 0;
  for (std::size_t j = 0; j < spline.piece_count(); ++j) {
    Vec3 last = spline.eval({j, 0});
    for (int k = 1; k <= per_piece; ++k) {
      const Vec3 p = spline.eval({j, static_cast<double>(k) / per_piece});
      length += norm(p - last);
      last = p;
    }
  }
  return length;
}

TEST(Spline, StraightLineIsParametrisedByArcLength) {
  // Handles bunched near the start: the Bézier parameter is far from arc length.
  const BezierSpline spline({{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}, {30, 0, 0}});
  EXPECT_NEAR(spline.length(), 30, 1e-9);
  for (double s : {0.0, 0.05, 1.0, 7.5, 15.0, 29.99, 30.0})
    EXPECT_NEAR(spline.point(s).x, s, 1e-9) << s;
  EXPECT_NEAR(norm(spline.tangent(12) - Vec3{1, 0, 0}), 0, 1e-12);
  EXPECT_NEAR(spline.curvature(12), 0, 1e-12);
}

TEST(Spline, LengthMatchesAFinePolyline) {
  const BezierSpline spline({{0, 0, 0},
                             {40, 10, 0},
                             {60, -30, 20},
                             {100, 0, 5},
                             {140, 30, -10},
                             {150, 80, 0},
                             {120, 100, 30}});
  const double fine = polyline_length(spline, 200000);
  EXPECT_NEAR(spline.length(), fine, 1e-6 * fine);
}

TEST(Spline, InverseArcLengthRoundTrips) {
  const BezierSpline spline({{0, 0, 0},
                             {40, 10, 0},
                             {60, -30, 20},
                             {100, 0, 5},
                             {140, 30, -10},
                             {150, 80, 0},
                             {120, 100, 30}});
  std::mt19937 random(7);
  std::uniform_real_distribution<double> pick(0, spline.length());
  for (int i = 0; i < 200; ++i) {
    const double s = pick(random);
    const auto at = spline.locate(s);
    EXPECT_NEAR(spline.arc_length_at(at), s, 1e-9) << s;
  }
  EXPECT_EQ(spline.locate(-5).piece, 0u);
  EXPECT_DOUBLE_EQ(spline.locate(-5).t, 0);
  EXPECT_NEAR(norm(spline.point(1e9) - Vec3{120, 100, 30}), 0, 1e-9);
}

TEST(Spline, CircleHasItsRadiusAndLength) {
  const double radius = 80;
  const BezierSpline spline(test::circular_arc(radius, std::numbers::pi, 16));
  EXPECT_NEAR(spline.length(), radius * std::numbers::pi, 1e-3);
  for (double s = 1; s < spline.length(); s += 17) {
    EXPECT_NEAR(spline.curvature(s), 1 / radius, 4e-3 / radius) << s;  // Hermite cubics
    EXPECT_NEAR(norm(spline.point(s)), radius, 1e-3);
  }
}

TEST(Spline, ControlPointArcLengths) {
  const BezierSpline spline(test::straight_line(90, 3));  // joints at 0, 30, 60, 90
  ASSERT_EQ(spline.control_points().size(), 10u);
  EXPECT_NEAR(spline.control_point_arc_length(0), 0, 1e-12);
  EXPECT_NEAR(spline.control_point_arc_length(1), 10, 1e-9);
  EXPECT_NEAR(spline.control_point_arc_length(3), 30, 1e-9);
  EXPECT_NEAR(spline.control_point_arc_length(5), 50, 1e-9);
  EXPECT_NEAR(spline.control_point_arc_length(9), 90, 1e-9);
  EXPECT_EQ(spline.nearest_control_point(44), 4u);
  EXPECT_EQ(spline.nearest_control_point(46), 5u);
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
