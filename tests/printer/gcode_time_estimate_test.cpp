#include <gtest/gtest.h>

#include <cmath>

#include "printer/gcode_time_estimate.hpp"

namespace zipfab::printer {
namespace {

TEST(GcodeTimeEstimate, TrapezoidAndTriangle) {
  // 50 mm/s at 1000 mm/s²: 0.05 s and 1.25 mm to accelerate, the same to stop, 97.5 mm cruising.
  EXPECT_NEAR(GcodeTimeEstimate::trapezoid_time_s(100, 0, 0, 50, 1000), 0.05 + 0.05 + 97.5 / 50,
              1e-12);
  // 1 mm never reaches 100 mm/s: the peak is sqrt(a L) = 31.62 mm/s, t = 2 peak / a.
  EXPECT_NEAR(GcodeTimeEstimate::trapezoid_time_s(1, 0, 0, 100, 1000), 2 * std::sqrt(1000.0) / 1000,
              1e-12);
  // Entering and leaving at full speed: plain cruise.
  EXPECT_NEAR(GcodeTimeEstimate::trapezoid_time_s(10, 50, 50, 50, 1000), 0.2, 1e-12);
}

TEST(GcodeTimeEstimate, LongMoveWithHugeAcceleration) {
  GcodeTimeEstimate estimate(1e9);
  estimate.add_move(100, 0, 0, 0, 50);
  EXPECT_NEAR(estimate.total_s(), 2.0, 1e-3);
}

TEST(GcodeTimeEstimate, CollinearSegmentsCostTheSameAsOneMove) {
  // 1000 segments of 0.1 mm: many look-ahead windows; straight junctions keep full speed.
  GcodeTimeEstimate split(1000);
  for (int i = 0; i < 1000; ++i) split.add_move(0.1, 0, 0, 0.005, 50);
  EXPECT_NEAR(split.total_s(), 2.05, 1e-6);
}

TEST(GcodeTimeEstimate, ReversalStops) {
  GcodeTimeEstimate estimate(1000);
  estimate.add_move(10, 0, 0, 0, 50);
  estimate.add_move(-10, 0, 0, 0, 50);
  EXPECT_NEAR(estimate.total_s(), 2 * (0.05 + 0.05 + 7.5 / 50), 1e-9);
}

TEST(GcodeTimeEstimate, RightAngleUsesJunctionDeviation) {
  GcodeTimeEstimate estimate(1000);
  estimate.add_move(10, 0, 0, 0, 50);
  estimate.add_move(0, 10, 0, 0, 50);
  // cos θ = 0: sin(θ/2) = √½, v² = a δ √½ / (1 − √½) = 31.38, v = 5.60 mm/s.
  const double s = std::sqrt(0.5);
  const double v = std::sqrt(1000 * 0.013 * s / (1 - s));
  EXPECT_NEAR(v, 5.602, 1e-3);
  const double expected = GcodeTimeEstimate::trapezoid_time_s(10, 0, v, 50, 1000) +
                          GcodeTimeEstimate::trapezoid_time_s(10, v, 0, 50, 1000);
  EXPECT_NEAR(estimate.total_s(), expected, 1e-9);
}

TEST(GcodeTimeEstimate, RetractionIsItsOwnMoveAndDwellAdds) {
  GcodeTimeEstimate estimate(1000);
  estimate.add_move(0, 0, 0, -1, 35);  // 1 mm of filament at 35 mm/s, triangle profile
  estimate.add_dwell(1.5);
  EXPECT_NEAR(estimate.total_s(), GcodeTimeEstimate::trapezoid_time_s(1, 0, 0, 35, 1000) + 1.5,
              1e-12);
  GcodeTimeEstimate nothing(1000);
  nothing.add_move(0, 0, 0, 0, 50);
  EXPECT_EQ(nothing.total_s(), 0);
}

}  // namespace
}  // namespace zipfab::printer
