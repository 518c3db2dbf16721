#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/mesh_check.hpp"
#include "geometry/structcurve/curvature_limit.hpp"
#include "geometry/structcurve/tooth_chain.hpp"
#include "tests/geometry/structcurve/design_test_curves.hpp"

namespace zipfab::geometry::structcurve {
namespace {

using ::testing::HasSubstr;
constexpr double pi = std::numbers::pi;

Design design_of(std::vector<Vec3> points, double theta) {
  Design d;
  d.source = "test.yaml";
  d.control_points = std::move(points);
  d.theta_deg.assign(d.control_points.size(), theta);
  d.point_lines.assign(d.control_points.size(), 0);
  return d;
}

TEST(Chain, CircularArcTeethCountSpacingAndAngles) {
  const double radius = 200;
  const Design d = design_of(test::circular_arc(radius, pi / 2, 16), 0);
  const BezierSpline spline(d.control_points);
  const CurveFrames frames(spline, d.theta_deg);
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  const auto chain = ToothChain::lay_out(t, frames);
  const double p = t.pitch();
  const int expected =
      static_cast<int>(std::floor((spline.length() - (t.u_max() - t.u_min())) / p)) + 1;
  EXPECT_EQ(static_cast<int>(chain.size()), expected);
  EXPECT_EQ(chain.count_in_chain(0) + chain.count_in_chain(1), chain.size());
  // N_Z points at the centre (θ = 0): chain A (+v) runs on the inner radius R - a.
  const double a = t.pivot_offset();
  const auto& teeth = chain.teeth();
  for (std::size_t i = 0; i + 2 < teeth.size(); ++i) {
    const double r_line = teeth[i].chain == 0 ? radius - a : radius + a;
    EXPECT_NEAR(norm(teeth[i].pivot), r_line, 2e-3 * r_line / radius);
    EXPECT_NEAR(norm(teeth[i + 2].pivot - teeth[i].pivot), 2 * r_line * std::sin(p / radius), 2e-3);
    const double turn =
        std::acos(std::clamp(dot(teeth[i].frame.tangent, teeth[i + 1].frame.tangent), -1.0, 1.0));
    EXPECT_NEAR(turn, p / radius, 3e-4);  // Hermite cubics: 0.5 % in the tangent
    EXPECT_NEAR(teeth[i + 1].s - teeth[i].s, p, 1e-12);
  }
}

TEST(Chain, OverTheInPlaneLimitFailsWithArcLengthAndControlPoint) {
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  const auto limits = CurvatureLimit::compute(t);
  ASSERT_GT(limits.in_plane, 0);
  // A straight run, then a bend tighter than the limit, then straight again.
  const double r = 0.6 / limits.in_plane;
  std::vector<Vec3> points = {{0, 0, 0}, {40, 0, 0}, {80, 0, 0}, {120, 0, 0}};
  const auto arc = test::circular_arc(r, pi / 2, 2);
  for (std::size_t k = 1; k < arc.size(); ++k) points.push_back({120 + arc[k].y, arc[k].x - r, 0});
  // (the arc starts at (r, 0) heading +y; turned to start at (120, 0) heading +x)
  const Design d = design_of(points, 0);
  const BezierSpline spline(d.control_points);
  const CurveFrames frames(spline, d.theta_deg);
  const auto chain = ToothChain::lay_out(t, frames);
  try {
    chain.check_curvature(limits, d);
    FAIL() << "accepted a bend of radius " << r;
  } catch (const DesignError& error) {
    const std::string message = error.what();
    EXPECT_THAT(message, HasSubstr("test.yaml: spline.control_points["));
    EXPECT_THAT(message, HasSubstr("bending in the zipper plane"));
    EXPECT_THAT(message, HasSubstr("at arc length"));
    EXPECT_THAT(message, HasSubstr(fmt::format("radius {:.1f} mm", 1 / limits.in_plane)));
  }
  // The same bend, gentler than the limit, passes.
  const Design gentle = design_of(test::circular_arc(1.5 / limits.in_plane, pi, 8), 0);
  const BezierSpline spline2(gentle.control_points);
  const CurveFrames frames2(spline2, gentle.theta_deg);
  EXPECT_NO_THROW(ToothChain::lay_out(t, frames2).check_curvature(limits, gentle));
}

TEST(Chain, OutOfPlaneBendIsLimitedToo) {
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  const auto limits = CurvatureLimit::compute(t);
  const Design d = design_of(test::circular_arc(0.5 / limits.out_of_plane, pi / 2, 8), 90);
  const BezierSpline spline(d.control_points);
  const CurveFrames frames(spline, d.theta_deg);
  const auto chain = ToothChain::lay_out(t, frames);
  EXPECT_THROW(
      {
        try {
          chain.check_curvature(limits, d);
        } catch (const DesignError& e) {
          EXPECT_THAT(e.what(), HasSubstr("out of the zipper plane"));
          throw;
        }
      },
      DesignError);
}

TEST(Chain, TooShortACurveIsRejected) {
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  const BezierSpline spline(test::straight_line(30));
  const CurveFrames frames(spline, {0, 0, 0, 0});
  EXPECT_THROW(ToothChain::lay_out(t, frames), DesignError);
}

TEST(Chain, AssembledMeshIsClosed) {
  for (const char* name : {"revolute-a", "revolute-b"}) {
    const auto t = ToothTemplate::make(name, {}, 0.8);
    const BezierSpline spline(test::helix(120, 20, 0.25, 4));
    const CurveFrames frames(spline, std::vector<double>(spline.control_points().size(), 30.0));
    const auto chain = ToothChain::lay_out(t, frames);
    const TriangleMesh mesh = chain.assembled_mesh();
    const MeshTopology topology(mesh);
    const auto report = MeshCheck::inspect(mesh, topology);
    EXPECT_EQ(report.boundary_edges, 0u) << name;
    EXPECT_EQ(report.non_manifold_edges, 0u) << name;
    EXPECT_EQ(report.inconsistent_edges, 0u) << name;
    EXPECT_GT(report.volume, 0) << name;
    // Every tooth's volume is about its profile area times its height.
    double expected = 0;
    for (std::size_t i = 0; i < chain.size(); ++i)
      for (std::size_t k = 0; k < t.slabs().size(); ++k)
        expected += poly::area(t.cleared_tooth(static_cast<int>(i), k).all()) *
                    (t.slabs()[k].w1 - t.slabs()[k].w0);
    EXPECT_NEAR(report.volume, expected, 0.03 * expected) << name;
  }
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
