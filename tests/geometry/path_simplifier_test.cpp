// PathSimplifier: fewer points within the deviation both ways, corners and long facets kept,
// the area of a curve kept (its chords are moved out), ends of open paths kept exactly.
#include "geometry/path_simplifier.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace zipfab::geometry {
namespace {

constexpr double resolution_mm = 0.5, deviation_mm = 0.025;

std::vector<Point2> circle(double r, int n, double cx = 0, double cy = 0) {
  std::vector<Point2> points;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    points.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  return points;
}

double area(const std::vector<Point2>& loop) {
  double twice = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const auto &a = loop[i], &b = loop[(i + 1) % loop.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return twice / 2;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

// The largest distance from any point of `from` (sampled every 0.005 mm along it) to `to`.
double one_way(const std::vector<Point2>& from, const std::vector<Point2>& to, bool closed) {
  const std::size_t segments_from = closed ? from.size() : from.size() - 1;
  const std::size_t segments_to = closed ? to.size() : to.size() - 1;
  double worst = 0;
  for (std::size_t i = 0; i < segments_from; ++i) {
    const Point2 &a = from[i], &b = from[(i + 1) % from.size()];
    const int steps = 1 + static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / 0.005);
    for (int s = 0; s <= steps; ++s) {
      const Point2 p{a.x + (b.x - a.x) * s / steps, a.y + (b.y - a.y) * s / steps};
      double nearest = 1e300;
      for (std::size_t k = 0; k < segments_to; ++k)
        nearest = std::min(nearest, distance_to_segment(p, to[k], to[(k + 1) % to.size()]));
      worst = std::max(worst, nearest);
    }
  }
  return worst;
}

double hausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b, bool closed) {
  return std::max(one_way(a, b, closed), one_way(b, a, closed));
}

TEST(PathSimplifier, SmallCircleKeepsItsAreaWithinTheDeviation) {
  // A 3 mm screw's wall, sliced at 0.047 mm segments: plain chords would lose 2 % of its area.
  const auto loop = circle(1.5, 200);
  const PathSimplifier simplifier(resolution_mm, deviation_mm);
  const auto out = simplifier.closed(loop);
  EXPECT_LE(out.size(), 30u);
  EXPECT_GE(out.size(), 10u);
  EXPECT_LE(hausdorff(loop, out, true), deviation_mm);
  EXPECT_NEAR(area(out) / area(loop), 1.0, 2e-3);
}

TEST(PathSimplifier, LargeCircleLosesMostPointsWithinTheDeviation) {
  const auto loop = circle(20, 1000);  // 0.126 mm segments
  const PathSimplifier simplifier(resolution_mm, deviation_mm);
  const auto out = simplifier.closed(loop);
  EXPECT_LE(out.size(), 1000u / 5);
  EXPECT_LE(hausdorff(loop, out, true), deviation_mm);
  EXPECT_NEAR(area(out) / area(loop), 1.0, 2e-4);
}

TEST(PathSimplifier, SplitEdgesCollapseToTheExactCorners) {
  // A 10 × 5 mm rectangle whose edges are cut into 0.1 mm and 2 mm pieces.
  std::vector<Point2> loop;
  const Point2 corners[4] = {{0, 0}, {10, 0}, {10, 5}, {0, 5}};
  for (int c = 0; c < 4; ++c) {
    const Point2 &a = corners[c], &b = corners[(c + 1) % 4];
    const int pieces = c % 2 == 0 ? 100 : 3;
    for (int i = 0; i < pieces; ++i)
      loop.push_back({a.x + (b.x - a.x) * i / pieces, a.y + (b.y - a.y) * i / pieces});
  }
  const auto out = PathSimplifier(resolution_mm, deviation_mm).closed(loop);
  ASSERT_EQ(out.size(), 4u);
  for (const auto& p : out) {
    bool at_corner = false;
    for (const auto& c : corners) at_corner |= p.x == c.x && p.y == c.y;
    EXPECT_TRUE(at_corner) << p.x << " " << p.y;
  }
}

TEST(PathSimplifier, FacetsLongerThanTheResolutionStay) {
  const auto dodecagon = circle(10, 12);  // 5.2 mm facets, 0.34 mm from the circle
  const auto out = PathSimplifier(resolution_mm, deviation_mm).closed(dodecagon);
  ASSERT_EQ(out.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(out[i].x, dodecagon[i].x);
    EXPECT_EQ(out[i].y, dodecagon[i].y);
  }
}

TEST(PathSimplifier, OpenPathKeepsItsEndsAndANoisyLineStaysWithin) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> noise(-0.02, 0.02);
  std::vector<Point2> line;
  for (int i = 0; i <= 400; ++i) line.push_back({i * 0.05, noise(random)});
  const auto out = PathSimplifier(resolution_mm, deviation_mm).open(line);
  EXPECT_LT(out.size(), line.size() / 4);
  EXPECT_EQ(out.front().x, line.front().x);
  EXPECT_EQ(out.front().y, line.front().y);
  EXPECT_EQ(out.back().x, line.back().x);
  EXPECT_EQ(out.back().y, line.back().y);
  EXPECT_LE(hausdorff(line, out, false), deviation_mm);
}

TEST(PathSimplifier, SBendsAndCornersNextToCurvesStayWithin) {
  // A wave of 0.3 mm amplitude and 4 mm period, then a right angle, then a quarter circle.
  std::vector<Point2> path;
  for (int i = 0; i <= 200; ++i) path.push_back({i * 0.05, 0.3 * std::sin(i * 0.05 * 1.5708)});
  for (int i = 1; i <= 100; ++i) path.push_back({10, path.back().y + 0.05});
  const Point2 bend = path.back();
  for (int i = 1; i <= 100; ++i) {
    const double a = std::numbers::pi / 2 * i / 100;
    path.push_back({bend.x - 3 + 3 * std::cos(a), bend.y + 3 * std::sin(a)});
  }
  const auto out = PathSimplifier(resolution_mm, deviation_mm).open(path);
  EXPECT_LT(out.size(), path.size() / 4);
  EXPECT_LE(hausdorff(path, out, false), deviation_mm);
}

TEST(PathSimplifier, ZeroResolutionOrDeviationKeepsEveryPoint) {
  const auto loop = circle(5, 300);
  EXPECT_EQ(PathSimplifier(0, deviation_mm).closed(loop).size(), 300u);
  EXPECT_EQ(PathSimplifier(resolution_mm, 0).closed(loop).size(), 300u);
}

TEST(PathSimplifier, ClipperLoopsAndIslandsKeepTheirOrientation) {
  // A disc with a hole: the contour counter-clockwise, the hole clockwise, in Clipper units.
  auto to_path = [](const std::vector<Point2>& points, bool reverse) {
    ClipperLib::Path path;
    for (const auto& p : points) path.push_back({to_units(p.x), to_units(p.y)});
    if (reverse) std::reverse(path.begin(), path.end());
    return path;
  };
  std::vector<Island> islands = {{to_path(circle(8, 600), false), to_path(circle(3, 300), true)}};
  const double outer = ClipperLib::Area(islands[0][0]), hole = ClipperLib::Area(islands[0][1]);
  PathSimplifier(resolution_mm, deviation_mm).simplify(islands);
  EXPECT_LT(islands[0][0].size(), 120u);
  EXPECT_LT(islands[0][1].size(), 100u);
  EXPECT_GT(ClipperLib::Area(islands[0][0]), 0);
  EXPECT_LT(ClipperLib::Area(islands[0][1]), 0);
  EXPECT_NEAR(ClipperLib::Area(islands[0][0]) / outer, 1.0, 1e-3);
  EXPECT_NEAR(ClipperLib::Area(islands[0][1]) / hole, 1.0, 1e-3);
}

}  // namespace
}  // namespace zipfab::geometry
