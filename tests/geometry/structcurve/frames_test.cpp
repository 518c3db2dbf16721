#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/structcurve/curve_frames.hpp"
#include "tests/geometry/structcurve/design_test_curves.hpp"

namespace zipfab::geometry::structcurve {
namespace {

constexpr double pi = std::numbers::pi;

void expect_orthonormal(const CurveFrame& f) {
  EXPECT_NEAR(norm(f.tangent), 1, 1e-9);
  EXPECT_NEAR(norm(f.normal), 1, 1e-9);
  EXPECT_NEAR(dot(f.tangent, f.normal), 0, 1e-9);
  EXPECT_NEAR(norm(f.binormal - cross(f.tangent, f.normal)), 0, 1e-9);
}

TEST(Frames, StraightRunUsesTheRotationMinimisingFrame) {
  const BezierSpline spline(test::straight_line(100, 2));
  const CurveFrames frames(spline, std::vector<double>(7, 0.0));
  for (double s : {0.0, 33.3, 50.0, 100.0}) {
    const auto f = frames.at(s);
    expect_orthonormal(f);
    EXPECT_FALSE(f.frenet);
    EXPECT_NEAR(norm(f.normal - Vec3{0, 1, 0}), 0, 1e-9);
    EXPECT_NEAR(norm(f.binormal - Vec3{0, 0, 1}), 0, 1e-9);
    EXPECT_NEAR(f.twist_rate, 0, 1e-9);
  }
}

TEST(Frames, ThetaIsInterpolatedInArcLengthBetweenControlPoints) {
  const BezierSpline spline(test::straight_line(30, 1));  // control points at s = 0, 10, 20, 30
  const CurveFrames frames(spline, {0, 30, 60, 90});
  EXPECT_NEAR(frames.theta_deg_at(15), 45, 1e-9);
  EXPECT_NEAR(frames.theta_deg_at(5), 15, 1e-9);
  const auto f = frames.at(15);
  // N_Z is the reference normal (+Y) turned by 45° about T (+X): toward +Z.
  EXPECT_NEAR(f.normal.y, std::cos(pi / 4), 1e-9);
  EXPECT_NEAR(f.normal.z, std::sin(pi / 4), 1e-9);
  EXPECT_NEAR(frames.at(30).normal.z, 1, 1e-9);
}

TEST(Frames, CircleAtThetaZeroBendsInTheZipperPlane) {
  const double radius = 80;
  const BezierSpline spline(test::circular_arc(radius, pi, 16));
  const CurveFrames frames(spline, std::vector<double>(49, 0.0));
  for (double s = 0; s <= spline.length(); s += 10) {
    const auto f = frames.at(s);
    expect_orthonormal(f);
    EXPECT_TRUE(f.frenet);
    const Vec3 inward = -(1.0 / norm(f.origin)) * f.origin;
    EXPECT_NEAR(dot(f.normal, inward), 1, 1e-6) << s;  // N_Z is the curve normal
    EXPECT_NEAR(f.curvature_in_plane, 1 / radius, 4e-3 / radius);
    EXPECT_NEAR(f.curvature_out_of_plane, 0, 1e-9);
    EXPECT_NEAR(std::abs(f.binormal.z), 1, 1e-9);
  }
}

TEST(Frames, CircleAtThetaNinetyBendsOutOfTheZipperPlane) {
  const double radius = 80;
  const BezierSpline spline(test::circular_arc(radius, pi, 16));
  const CurveFrames frames(spline, std::vector<double>(49, 90.0));
  for (double s = 0; s <= spline.length(); s += 10) {
    const auto f = frames.at(s);
    const Vec3 inward = -(1.0 / norm(f.origin)) * f.origin;
    EXPECT_NEAR(dot(f.normal, inward), 0, 1e-6) << s;  // N_Z perpendicular to the curve normal
    EXPECT_NEAR(std::abs(f.normal.z), 1, 1e-6);
    EXPECT_NEAR(f.curvature_in_plane, 0, 1e-7);
    EXPECT_NEAR(std::abs(f.curvature_out_of_plane), 1 / radius, 4e-3 / radius);
  }
}

TEST(Frames, HelixFollowsItsFrenetNormal) {
  const double radius = 50, rise = 10;
  const BezierSpline spline(test::helix(radius, rise, 1.5, 36));
  const CurveFrames zero(spline, std::vector<double>(spline.control_points().size(), 0.0));
  const CurveFrames ninety(spline, std::vector<double>(spline.control_points().size(), 90.0));
  const double torsion = rise / (radius * radius + rise * rise);
  for (double s = 5; s < spline.length() - 5; s += 23) {
    const auto f0 = zero.at(s);
    const auto f90 = ninety.at(s);
    expect_orthonormal(f0);
    // The helix's Frenet normal points horizontally at the axis.
    const Vec3 to_axis = normalized(Vec3{-f0.origin.x, -f0.origin.y, 0});
    EXPECT_NEAR(dot(f0.normal, to_axis), 1, 1e-5) << s;
    EXPECT_NEAR(dot(f90.normal, to_axis), 0, 5e-4) << s;  // Hermite cubics
    EXPECT_NEAR(std::abs(dot(f90.normal, cross(f0.tangent, to_axis))), 1, 1e-5);
    EXPECT_TRUE(f0.frenet);
    // Following the Frenet normal turns N_Z about T at the torsion, relative to the RMF.
    EXPECT_NEAR(std::abs(zero.samples()[static_cast<std::size_t>(
                                            s / (zero.length() / (zero.samples().size() - 1)))]
                             .twist_rate),
                torsion, 2e-4);
  }
}

TEST(Frames, InflectionDoesNotFlipTheTeeth) {
  const BezierSpline spline({{0, 0, 0}, {30, 30, 0}, {60, -30, 0}, {90, 0, 0}});
  const CurveFrames frames(spline, {0, 0, 0, 0});
  bool saw_reversed = false, saw_forward = false;
  Vec3 last = frames.at(0).normal;
  for (double s = 0.25; s <= spline.length(); s += 0.25) {
    const auto f = frames.at(s);
    expect_orthonormal(f);
    EXPECT_GT(dot(f.normal, last), 0.995) << s;  // no flip between neighbouring teeth
    EXPECT_NEAR(f.binormal.z, frames.at(0).binormal.z, 1e-9) << s;  // W keeps its side
    if (f.frenet) (f.reversed ? saw_reversed : saw_forward) = true;
    last = f.normal;
  }
  EXPECT_TRUE(saw_forward);
  EXPECT_TRUE(saw_reversed);  // past the inflection the frame reports -N_F rather than flipping
  // Away from the inflection the tooth normal is the curve normal (up to its sign).
  const auto f = frames.at(10);
  const BezierSpline& c = frames.spline();
  const auto at = c.locate(10);
  const Vec3 d2 = c.second_derivative(at);
  const Vec3 nf = normalized(d2 - dot(d2, f.tangent) * f.tangent);
  EXPECT_NEAR(std::abs(dot(f.normal, nf)), 1, 1e-6);
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
