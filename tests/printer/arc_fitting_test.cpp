// ArcFitter and MarlinArc: arcs where the segments lie on a circle, and only there; the chords
// Marlin cuts each arc into stay within the deviation of the segments the arc replaced, sampled
// every 5 µm both ways; Marlin's segment counts, R form and long arcs; an arc rewritten as G1
// lines for a firmware without arcs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "geometry/arc_fitter.hpp"
#include "printer/gcode_source.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/marlin_arc.hpp"

namespace zipfab::printer {
namespace {

using geometry::ArcFitOptions;
using geometry::ArcFitter;
using geometry::FittedMove;
using geometry::Point2;

constexpr double deviation_mm = 0.025;

// n + 1 points on a circle from angle a0 to a1 (radians), on the 0.001 mm grid.
std::vector<Point2> arc_points(double r, double a0, double a1, int n, double cx = 100,
                               double cy = 100) {
  std::vector<Point2> points;
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    points.push_back({std::round((cx + r * std::cos(a)) * 1000) / 1000,
                      std::round((cy + r * std::sin(a)) * 1000) / 1000});
  }
  return points;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

double distance_to_polyline(const Point2& p, const std::vector<Point2>& line) {
  double best = 1e300;
  for (std::size_t i = 1; i < line.size(); ++i)
    best = std::min(best, distance_to_segment(p, line[i - 1], line[i]));
  return best;
}

// The largest distance from `from` (sampled every 5 µm) to `to`.
double farthest(const std::vector<Point2>& from, const std::vector<Point2>& to) {
  double worst = 0;
  for (std::size_t i = 1; i < from.size(); ++i) {
    const Point2 a = from[i - 1], b = from[i];
    const int n = std::max(1, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / 0.005));
    for (int k = 0; k <= n; ++k) {
      const Point2 p{a.x + (b.x - a.x) * k / n, a.y + (b.y - a.y) * k / n};
      worst = std::max(worst, distance_to_polyline(p, to));
    }
  }
  return worst;
}

// The fitted path as Marlin plans it: every arc cut into its segments.
std::vector<Point2> as_marlin_plans(const Point2& start, const std::vector<FittedMove>& moves) {
  std::vector<Point2> out{start};
  for (const auto& move : moves) {
    if (!move.arc) {
      out.push_back(move.end);
      continue;
    }
    const Point2 from = out.back();
    const MarlinArc arc{{from.x, from.y},
                        {move.end.x, move.end.y},
                        move.centre.x - from.x,
                        move.centre.y - from.y,
                        move.clockwise};
    for (const auto& p : arc.segments()) out.push_back({p.x, p.y});
  }
  return out;
}

std::size_t arcs_in(const std::vector<FittedMove>& moves) {
  return static_cast<std::size_t>(
      std::count_if(moves.begin(), moves.end(), [](const FittedMove& m) { return m.arc; }));
}

void expect_within_deviation(const std::vector<Point2>& points,
                             const std::vector<FittedMove>& moves) {
  const auto planned = as_marlin_plans(points.front(), moves);
  EXPECT_LE(farthest(planned, points), deviation_mm);
  EXPECT_LE(farthest(points, planned), deviation_mm);
  EXPECT_NEAR(planned.back().x, points.back().x, 1e-9);
  EXPECT_NEAR(planned.back().y, points.back().y, 1e-9);
}

TEST(ArcFitter, SmallAndLargeCirclesBecomeAFewArcsWithinTheDeviation) {
  const ArcFitter fitter{ArcFitOptions{}};
  for (const double r : {1.0, 3.0, 14.0, 60.0}) {
    // A closed loop of 0.3 mm segments, its first point repeated at the end.
    const int n = static_cast<int>(2 * std::numbers::pi * r / 0.3);
    const auto loop = arc_points(r, 0.3, 0.3 + 2 * std::numbers::pi, n);
    const auto moves = fitter.fit(loop);
    SCOPED_TRACE("radius " + std::to_string(r));
    EXPECT_LE(moves.size(), 4U) << n << " segments";
    EXPECT_GE(arcs_in(moves), 1U);
    expect_within_deviation(loop, moves);
    double length = 0;
    for (const auto& m : moves) length += m.length_mm;
    EXPECT_NEAR(length, 2 * std::numbers::pi * r, 0.01 * r);
  }
}

TEST(ArcFitter, APolygonWhoseFacetsAreDeeperThanTheDeviationStaysSegments) {
  const ArcFitter fitter{ArcFitOptions{}};
  // 24 facets on R 10: each chord is 0.086 mm inside the circle.
  const auto loop = arc_points(10, 0, 2 * std::numbers::pi, 24);
  const auto moves = fitter.fit(loop);
  EXPECT_EQ(arcs_in(moves), 0U);
  ASSERT_EQ(moves.size(), 24U);
  for (std::size_t i = 0; i < moves.size(); ++i) {
    EXPECT_EQ(moves[i].end.x, loop[i + 1].x);
    EXPECT_EQ(moves[i].end.y, loop[i + 1].y);
  }
  // A 60-gon on R 14 (PrusaSlicer's cylinder): 0.019 mm deep, within the deviation.
  const auto cylinder = arc_points(14, 0, 2 * std::numbers::pi, 60);
  const auto fitted = fitter.fit(cylinder);
  EXPECT_LE(fitted.size(), 3U);
  expect_within_deviation(cylinder, fitted);
}

TEST(ArcFitter, StraightLinesCornersAndShortRunsAreLeftAlone) {
  const ArcFitter fitter{ArcFitOptions{}};
  const std::vector<Point2> square{{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}};
  EXPECT_EQ(arcs_in(fitter.fit(square)), 0U);
  const std::vector<Point2> line{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}};
  const auto moves = fitter.fit(line);
  EXPECT_EQ(arcs_in(moves), 0U);
  EXPECT_EQ(moves.size(), 5U);
  // Two segments on a circle are fewer than the three an arc needs.
  EXPECT_EQ(arcs_in(fitter.fit(arc_points(10, 0, 0.2, 2))), 0U);
  EXPECT_EQ(arcs_in(fitter.fit(arc_points(10, 0, 0.3, 3))), 1U);
  // Tighter than the nozzle: segments.
  EXPECT_EQ(arcs_in(fitter.fit(arc_points(0.3, 0, 3, 12))), 0U);
}

TEST(ArcFitter, AnSBendIsTwoArcsTurningOppositeWays) {
  const ArcFitter fitter{ArcFitOptions{}};
  auto points = arc_points(10, std::numbers::pi, 0, 60, 0, 0);  // clockwise over the top
  const auto second = arc_points(10, std::numbers::pi, 2 * std::numbers::pi, 60, 20, 0);
  points.insert(points.end(), second.begin() + 1, second.end());  // counter-clockwise below
  const auto moves = fitter.fit(points);
  ASSERT_EQ(moves.size(), 2U);
  EXPECT_TRUE(moves[0].arc && moves[1].arc);
  EXPECT_TRUE(moves[0].clockwise);
  EXPECT_FALSE(moves[1].clockwise);
  EXPECT_NEAR(moves[0].centre.x, 0, 0.002);
  EXPECT_NEAR(moves[1].centre.x, 20, 0.002);
  expect_within_deviation(points, moves);
}

TEST(ArcFitter, NoisyCurvesStayWithinTheDeviation) {
  const ArcFitter fitter{ArcFitOptions{}};
  auto points = arc_points(20, 0, 2, 160);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double wobble = 0.01 * std::sin(static_cast<double>(i) * 1.7);
    const double a = std::atan2(points[i].y - 100, points[i].x - 100);
    points[i].x += wobble * std::cos(a);
    points[i].y += wobble * std::sin(a);
  }
  const auto moves = fitter.fit(points);
  EXPECT_LT(moves.size(), points.size() / 4);
  expect_within_deviation(points, moves);
}

TEST(MarlinArc, SegmentsAsMarlinCutsThem) {
  // A quarter turn of R 10: 15.7 mm gives 16 segments of 1 mm, but a quarter of 72 is 18.
  const MarlinArc quarter{{110, 100, 0.3, 0}, {100, 110, 0.3, 1.0}, -10, 0, false};
  EXPECT_NEAR(quarter.sweep_rad(), std::numbers::pi / 2, 1e-12);
  auto segments = quarter.segments();
  ASSERT_EQ(segments.size(), 18U);
  for (const auto& p : segments) EXPECT_NEAR(std::hypot(p.x - 100, p.y - 100), 10, 1e-9);
  EXPECT_NEAR(segments[8].e, 0.5, 1e-12);
  EXPECT_EQ(segments.back().e, 1.0);
  // The same ends clockwise: the long way round, three quarters, 47 segments of 1 mm.
  const MarlinArc long_way{{110, 100, 0, 0}, {100, 110, 0, 0}, -10, 0, true};
  EXPECT_NEAR(long_way.sweep_rad(), 1.5 * std::numbers::pi, 1e-12);
  segments = long_way.segments();
  ASSERT_EQ(segments.size(), 54U);  // 47 by length, but 3/4 of 72 = 54
  EXPECT_LT(segments[20].y, 100);   // below the centre: it went round the bottom
  // A long flat arc: R 100 over 0.5 rad is 50 mm, 50 segments (more than 72 × 0.08 = 6).
  const MarlinArc flat{
      {200, 100, 0, 0}, {100 + 100 * std::cos(0.5), 100 + 100 * std::sin(0.5)}, -100, 0, false};
  EXPECT_EQ(flat.segments().size(), 50U);
  // A whole circle (the end is the start): at least 72.
  const MarlinArc whole{{110, 100}, {110, 100}, -10, 0, false};
  EXPECT_EQ(whole.segments().size(), 72U);
  // Under a micrometre of travel (R 1 µm, 0.1 rad): Marlin skips it.
  const MarlinArc tiny{{0, 0}, {0.000005, -0.0001}, 0.001, 0, false};
  ASSERT_LT(tiny.radius() * tiny.sweep_rad(), 0.001);
  EXPECT_EQ(tiny.segment_count(), 0);
  EXPECT_TRUE(tiny.segments().empty());
}

TEST(MarlinArc, TheRFormFindsTheCentreAsMarlinDoes) {
  const auto ccw = MarlinArc::from_radius({110, 100}, {100, 110}, 10, false);
  ASSERT_TRUE(ccw);
  EXPECT_NEAR(ccw->i, -10, 1e-9);
  EXPECT_NEAR(ccw->j, 0, 1e-9);
  // R < 0: the long way, centre on the other side.
  const auto ccw_long = MarlinArc::from_radius({110, 100}, {100, 110}, -10, false);
  ASSERT_TRUE(ccw_long);
  EXPECT_NEAR(ccw_long->i, 0, 1e-9);
  EXPECT_NEAR(ccw_long->j, 10, 1e-9);
  EXPECT_NEAR(ccw_long->sweep_rad(), 1.5 * std::numbers::pi, 1e-9);
  // |R| shorter than half the chord: the centre is the chord's midpoint (a half circle).
  const auto half = MarlinArc::from_radius({0, 0}, {10, 0}, 1, true);
  ASSERT_TRUE(half);
  EXPECT_NEAR(half->i, 5, 1e-9);
  EXPECT_NEAR(half->j, 0, 1e-9);
  EXPECT_FALSE(MarlinArc::from_radius({5, 5}, {5, 5}, 3, true));
}

TEST(MarlinArc, AnArcBecomesTheG1LinesMarlinWouldPlan) {
  MotionModes modes;
  std::string error;
  EXPECT_FALSE(arc_as_lines("G3 X100 Y110 I-10 J0 E1", modes, error));
  EXPECT_NE(error.find("position"), std::string::npos) << error;
  for (const char* setup : {"G90", "M82", "G92 X110 Y100 Z0.3 E5", "G1 F1200"})
    modes.note_command(setup);
  auto lines = arc_as_lines("G3 X100 Y110 I-10 J0 E6 F1800", modes, error);
  ASSERT_TRUE(lines) << error;
  ASSERT_EQ(lines->size(), 18U);
  EXPECT_EQ(lines->front(), "G1 X109.962 Y100.872 E5.05556 F1800");  // 5° on
  EXPECT_EQ(lines->back(), "G1 X100 Y110 E6");
  for (const auto& line : *lines) modes.note_command(line);
  EXPECT_EQ(*modes.x(), 100);
  EXPECT_EQ(*modes.e(), 6);
  // Relative E and XYZ: the steps add up to the arc's exactly.
  MotionModes relative;
  for (const char* setup : {"G92 X110 Y100 Z0.3 E0", "G91", "M83"}) relative.note_command(setup);
  lines = arc_as_lines("G3 X-10 Y10 I-10 J0 E1", relative, error);
  ASSERT_TRUE(lines) << error;
  for (const auto& line : *lines) relative.note_command(line);
  EXPECT_NEAR(*relative.x(), 100, 1e-9);
  EXPECT_NEAR(*relative.y(), 110, 1e-9);
  EXPECT_NEAR(*relative.e(), 1, 1e-9);
  EXPECT_FALSE(arc_as_lines("G1 X5", modes, error));
  EXPECT_FALSE(arc_as_lines("G2 X5 Y5", modes, error));
  EXPECT_NE(error.find("I and J"), std::string::npos) << error;
}

TEST(MarlinArc, HostileArcsAreRefusedWithTheReason) {
  MotionModes modes;
  for (const char* setup : {"G90", "M82", "G92 X10 Y10 Z0.3 E0"}) modes.note_command(setup);
  std::string error;
  // A radius of a kilometre round a whole turn: 6.3 million segments, beyond Marlin's 16 bits.
  EXPECT_FALSE(MarlinArc::from_command("G2 X10 Y10 I1000000 J0 E1", modes, error));
  EXPECT_NE(error.find("65535"), std::string::npos) << error;
  EXPECT_FALSE(arc_as_lines("G2 X10 Y10 I1000000 J0 E1", modes, error));
  EXPECT_FALSE(MarlinArc::from_command("G2 X100000000 Y10 I5 J0", modes, error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  EXPECT_FALSE(MarlinArc::from_command("G3 X20 Y10 I5 J0 E99999999", modes, error));
  // R 0 is no radius (Marlin: "Arc radius error").
  EXPECT_FALSE(MarlinArc::from_command("G3 X20 Y10 R0", modes, error));
  EXPECT_NE(error.find("I and J"), std::string::npos) << error;
  // A start beyond the range (G92 X with 300 digits) is refused too: its steps would overflow.
  MotionModes far;
  far.note_command("G92 X" + std::string(300, '9') + " Y0 Z0 E0");
  EXPECT_FALSE(MarlinArc::from_command("G2 X0 Y0 I1 J0", far, error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  const MarlinArc huge{{0, 0}, {0, 0}, 1e200, 1e200, false};
  EXPECT_TRUE(huge.segments().empty());
  EXPECT_TRUE(MarlinArc::from_command("G3 X20 Y10 I5 J0 E1", modes, error)) << error;
}

TEST(MarlinArc, TheScanRefusesABadArcBeforeAnythingIsSent) {
  const auto dir = std::filesystem::temp_directory_path() / "zipfab-arc-scan";
  std::filesystem::create_directories(dir);
  const auto file = dir / "bad-arc.gcode";
  std::ofstream(file) << "G28\nG1 X10 Y10 Z0.3 F3000\nG2 X20 Y10 E1\n";
  const LineProtocol protocol(96);
  try {
    GcodeSource::scan(file, protocol);
    ADD_FAILURE() << "an arc without a centre was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad-arc.gcode:3: an arc needs I and J"),
              std::string::npos)
        << e.what();
  }
  // Right after G28 the start is not known: the arc is checked from 0 on the unknown axes.
  std::ofstream(file) << "G28\nG2 X20 Y10 I5 J0 E1\n";
  EXPECT_EQ(GcodeSource::scan(file, protocol).commands, 2U);
}

}  // namespace
}  // namespace zipfab::printer
