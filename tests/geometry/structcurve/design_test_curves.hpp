// Control points of test curves (lines, circles, helices, S-curves) as Bézier splines.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve::test {

// Hermite interpolation of a parametric curve on [t0, t1] by `pieces` cubic Bézier pieces.
inline std::vector<Vec3> bezier_of(const std::function<Vec3(double)>& r,
                                   const std::function<Vec3(double)>& dr, double t0, double t1,
                                   int pieces) {
  std::vector<Vec3> points;
  const double h = (t1 - t0) / pieces;
  for (int j = 0; j < pieces; ++j) {
    const double a = t0 + j * h, b = a + h;
    if (j == 0) points.push_back(r(a));
    points.push_back(r(a) + (h / 3) * dr(a));
    points.push_back(r(b) - (h / 3) * dr(b));
    points.push_back(r(b));
  }
  return points;
}

inline std::vector<Vec3> straight_line(double length, int pieces = 1) {
  return bezier_of(
      [](double t) {
        return Vec3{t, 0, 0};
      },
      [](double) {
        return Vec3{1, 0, 0};
      },
      0, length, pieces);
}

// Circle of radius R in the XY plane, centred at the origin, from angle 0 to `sweep` radians.
inline std::vector<Vec3> circular_arc(double radius, double sweep, int pieces) {
  return bezier_of(
      [radius](double a) {
        return Vec3{radius * std::cos(a), radius * std::sin(a), 0};
      },
      [radius](double a) {
        return Vec3{-radius * std::sin(a), radius * std::cos(a), 0};
      },
      0, sweep, pieces);
}

// Helix about Z: radius R, rise c per radian, `turns` turns.
inline std::vector<Vec3> helix(double radius, double rise, double turns, int pieces) {
  return bezier_of(
      [=](double a) {
        return Vec3{radius * std::cos(a), radius * std::sin(a), rise * a};
      },
      [=](double a) {
        return Vec3{-radius * std::sin(a), radius * std::cos(a), rise};
      },
      0, 2 * std::numbers::pi * turns, pieces);
}

}  // namespace zipfab::geometry::structcurve::test
