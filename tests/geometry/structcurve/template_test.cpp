#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/structcurve/template_check.hpp"
#include "geometry/structcurve/tooth_template.hpp"

namespace zipfab::geometry::structcurve {
namespace {

using ::testing::HasSubstr;

struct Case {
  const char* name;
  double tolerance;
};

class TemplateChecks : public ::testing::TestWithParam<Case> {};

TEST_P(TemplateChecks, PassOnSampledMotions) {
  const auto [name, tolerance] = GetParam();
  const auto t = ToothTemplate::make(name, {}, tolerance);
  const auto report = TemplateCheck::run(t);
  SCOPED_TRACE(report.summary());
  // (1) swings in about e_i without penetrating an earlier tooth by more than the tolerance
  EXPECT_TRUE(report.swing_ok);
  EXPECT_LE(report.swing_max_penetration, tolerance);
  // (2) a 0.2 mm translation in any direction penetrates: a hinge, not just contact arcs
  EXPECT_TRUE(report.hold_ok);
  EXPECT_GE(report.hold_min_penetration, TemplateCheck::penetration_threshold);
  // (3) locked by the next two teeth about both pivots
  EXPECT_TRUE(report.lock_ok);
  EXPECT_GE(report.lock_min_penetration, TemplateCheck::penetration_threshold);
  // the printed joint (with its gaps) still holds the chains together
  EXPECT_TRUE(report.retains);
  EXPECT_GT(report.snap_interference, 0.0);
  EXPECT_TRUE(report.ok());
}

INSTANTIATE_TEST_SUITE_P(BothTemplatesThreeTolerances, TemplateChecks,
                         ::testing::Values(Case{"revolute-a", 0.6}, Case{"revolute-a", 0.8},
                                           Case{"revolute-a", 1.2}, Case{"revolute-b", 0.6},
                                           Case{"revolute-b", 0.8}, Case{"revolute-b", 1.2}));

TEST(ToothTemplate, ContactArcsOnlyWouldNotHold) {
  // A deliberately broken check target: with the socket around tooth i-1's peg removed, the
  // remaining contacts (arcs about e_i) let tooth 4 slide; the hold measure sees it.
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  const Point2 e4 = t.pivot(4);
  const auto socket_area = poly::to_paths({poly::circle(e4, t.socket_radius() + 0.01)});
  const auto tooth = poly::subtract(poly::to_paths(t.tooth(4, 0).all()), socket_area);
  const auto earlier =
      poly::unite_all({poly::to_paths(t.tooth(3, 0).all()), poly::to_paths(t.tooth(2, 0).all())});
  const Rigid2 up = Rigid2::translation(0, 0.2);
  const double depth = poly::penetration_depth(
      poly::to_paths(poly::transformed(poly::to_polygons(tooth), up)), earlier);
  EXPECT_LT(depth, TemplateCheck::penetration_threshold);
}

TEST(ToothTemplate, ChainsAreMirrorImages) {
  const auto t = ToothTemplate::make("revolute-a", {}, 0.8);
  EXPECT_EQ(ToothTemplate::chain_of(4), 0);
  EXPECT_EQ(ToothTemplate::chain_of(-3), 1);
  EXPECT_NEAR(t.pivot(3).x, 3 * t.pitch(), 1e-12);
  EXPECT_NEAR(t.pivot(3).y, -t.pivot_offset(), 1e-12);
  const double area_a = poly::area(t.tooth(0, 0).all());
  const double area_b = poly::area(t.tooth(1, 0).all());
  EXPECT_GT(area_a, 50);
  EXPECT_NEAR(area_a, area_b, 1e-6 * area_a);
  // Tooth 2 is tooth 0 moved by two pitches.
  const auto b0 = poly::bounds(t.tooth(0, 0).all()), b2 = poly::bounds(t.tooth(2, 0).all());
  EXPECT_NEAR(b2.min_x - b0.min_x, 2 * t.pitch(), 1e-9);
}

TEST(ToothTemplate, ClearedNeighboursAreTheToleranceApart) {
  for (const char* name : {"revolute-a", "revolute-b"}) {
    const auto t = ToothTemplate::make(name, {}, 0.8);
    for (std::size_t k = 0; k < t.slabs().size(); ++k)
      for (int j = 1; j <= 4; ++j) {
        const double d = poly::distance(t.cleared_tooth(0, k).all(), t.cleared_tooth(j, k).all());
        EXPECT_GE(d, 0.8 - 1e-3) << name << " slab " << k << " tooth " << j;
      }
    // Nominal neighbours touch (the check's geometry has no gaps).
    EXPECT_LT(poly::distance(t.tooth(0, 0).all(), t.tooth(1, 0).all()), 0.01) << name;
  }
}

TEST(ToothTemplate, RevoluteBHidesItsJointsBetweenCovers) {
  const auto t = ToothTemplate::make("revolute-b", {}, 0.8);
  ASSERT_EQ(t.slabs().size(), 5u);
  EXPECT_TRUE(t.needs_support());
  EXPECT_DOUBLE_EQ(t.slabs().back().w1, t.params().height);
  // The bottom and top slabs cover tooth -1's peg at e_0; the peg exists only in the middle.
  const Point2 e0 = t.pivot(0);
  EXPECT_TRUE(poly::point_inside(t.tooth(0, 0).body, e0));
  EXPECT_TRUE(poly::point_inside(t.tooth(0, 4).body, e0));
  EXPECT_FALSE(poly::point_inside(t.tooth(0, 2).body, e0));
  EXPECT_TRUE(poly::point_inside(t.tooth(-1, 2).peg, e0));
  EXPECT_TRUE(t.tooth(-1, 1).peg.empty());
  EXPECT_FALSE(ToothTemplate::make("revolute-a", {}, 0.8).needs_support());
}

TEST(ToothTemplate, SizesThatDoNotFitNameTheKey) {
  auto error = [](ToothSize size) {
    try {
      ToothTemplate::make("revolute-a", size, 0.8);
    } catch (const DesignError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ToothSize narrow;
  narrow.width = 12;
  EXPECT_THAT(error(narrow), HasSubstr("tooth.width: 12 mm does not fit revolute-a"));
  ToothSize short_pitch;
  short_pitch.pitch = 4;
  EXPECT_THAT(error(short_pitch), HasSubstr("tooth.pitch: 4 mm is out of range"));
  ToothSize thin;
  thin.height = 1;
  EXPECT_THAT(error(thin), HasSubstr("tooth.height: 1 mm"));
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
