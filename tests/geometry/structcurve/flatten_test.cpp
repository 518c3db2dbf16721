#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/structcurve/chain_flattening.hpp"
#include "geometry/structcurve/tooth_clearance.hpp"
#include "tests/geometry/structcurve/design_test_curves.hpp"

namespace zipfab::geometry::structcurve {
namespace {

constexpr double pi = std::numbers::pi;

struct Built {
  BezierSpline spline;
  CurveFrames frames;
  ToothTemplate tooth_template;
  ToothChain chain;
  FlatChain flat;
  Built(std::vector<Vec3> points, double theta, const char* name = "revolute-a",
        double tolerance = 0.8)
      : spline(std::move(points)),
        frames(spline, std::vector<double>(spline.control_points().size(), theta)),
        tooth_template(ToothTemplate::make(name, {}, tolerance)),
        chain(ToothChain::lay_out(tooth_template, frames)),
        flat(ChainFlattening::flatten(chain)) {}
};

double xor_area(const Polygons2& a, const Polygons2& b) {
  const auto pa = poly::to_paths(a), pb = poly::to_paths(b);
  return std::abs(poly::area(poly::subtract(pa, pb))) +
         std::abs(poly::area(poly::subtract(pb, pa)));
}

TEST(Flatten, StraightSplineGivesTheStraightTemplateChain) {
  for (const char* name : {"revolute-a", "revolute-b"}) {
    const Built b(test::straight_line(200, 2), 0, name);
    const auto& t = b.tooth_template;
    ASSERT_GE(b.flat.teeth().size(), 10u);
    for (const auto& tooth : b.flat.teeth()) {
      EXPECT_NEAR(tooth.pivot.x, t.pivot(tooth.index).x, 1e-9);
      EXPECT_NEAR(tooth.pivot.y, t.pivot(tooth.index).y, 1e-9);
      EXPECT_NEAR(tooth.angle, 0, 1e-12);
      for (std::size_t k = 0; k < t.slabs().size(); ++k) {
        const double area = poly::area(t.tooth(tooth.index, k).all());
        EXPECT_LT(xor_area(tooth.slabs[k], t.tooth(tooth.index, k).all()), 1e-4 * area)
            << name << " tooth " << tooth.index << " slab " << k;
      }
    }
  }
}

// Polyline through a chain's pivots: its attachment line.
double attachment_length_3d(const ToothChain& chain, int c) {
  double length = 0;
  const auto& teeth = chain.teeth();
  for (std::size_t i = c; i + 2 < teeth.size(); i += 2)
    length += norm(teeth[i + 2].pivot - teeth[i].pivot);
  return length;
}

double attachment_length_flat(const FlatChain& flat, int c) {
  double length = 0;
  const auto& teeth = flat.teeth();
  for (std::size_t i = c; i + 2 < teeth.size(); i += 2)
    length += std::hypot(teeth[i + 2].pivot.x - teeth[i].pivot.x,
                         teeth[i + 2].pivot.y - teeth[i].pivot.y);
  return length;
}

TEST(Flatten, HelixKeepsItsAttachmentLineLength) {
  const Built b(test::helix(60, 15, 1.0, 24), 0);
  for (int c : {0, 1}) {
    const double in_space = attachment_length_3d(b.chain, c);
    const double on_bed = attachment_length_flat(b.flat, c);
    EXPECT_GT(in_space, 300);
    EXPECT_NEAR(on_bed, in_space, 1e-3 * in_space);  // ±0.1 %
  }
  // Every consecutive pivot distance is the 3D one, within 0.01 mm.
  const auto& teeth = b.chain.teeth();
  const auto& flat = b.flat.teeth();
  for (std::size_t i = 0; i + 2 < teeth.size(); ++i)
    for (std::size_t j : {i + 1, i + 2}) {
      const double d3 = norm(teeth[j].pivot - teeth[i].pivot);
      const double d2 =
          std::hypot(flat[j].pivot.x - flat[i].pivot.x, flat[j].pivot.y - flat[i].pivot.y);
      EXPECT_NEAR(d2, d3, 0.01) << i << " " << j;
    }
}

TEST(Flatten, PlanarCurveAtThetaZeroFlattensToItself) {
  const Built b(test::circular_arc(150, pi, 16), 0);
  const auto& teeth = b.chain.teeth();
  const auto& flat = b.flat.teeth();
  for (std::size_t i = 0; i < teeth.size(); i += 3)
    for (std::size_t j = i + 1; j < teeth.size(); j += 4) {
      const double d3 = norm(teeth[j].pivot - teeth[i].pivot);
      const double d2 =
          std::hypot(flat[j].pivot.x - flat[i].pivot.x, flat[j].pivot.y - flat[i].pivot.y);
      EXPECT_NEAR(d2, d3, 1e-6 * 150) << i << " " << j;
    }
  // The flat teeth turn by pitch / radius each, like the curve.
  for (std::size_t i = 1; i + 2 < flat.size(); ++i)
    EXPECT_NEAR(flat[i + 1].angle - flat[i].angle, b.tooth_template.pitch() / 150, 3e-4);
}

TEST(Flatten, OutOfPlaneBendUnrollsToAStraightStrip) {
  const Built b(test::circular_arc(150, pi / 2, 16), 90);
  const auto& flat = b.flat.teeth();
  EXPECT_NEAR(flat.back().angle - flat.front().angle, 0, 1e-3);
}

TEST(Clearance, NeighboursEndAtLeastTheToleranceApart) {
  for (double tolerance : {0.6, 1.2}) {
    Built b(test::helix(80, 12, 0.6, 16), 45, "revolute-a", tolerance);
    ToothClearance::apply(b.flat, tolerance);
    std::vector<const FlatTooth*> all;
    for (const auto& tooth : b.flat.teeth()) all.push_back(&tooth);
    EXPECT_GE(ToothClearance::min_neighbour_distance(all), tolerance - 1e-3) << tolerance;
    // And nothing vanished: every tooth keeps most of its area.
    for (const auto& tooth : b.flat.teeth())
      EXPECT_GT(poly::area(tooth.footprint()),
                0.7 * poly::area(b.tooth_template.footprint(tooth.index, false)));
  }
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
