#include <gtest/gtest.h>

#include <numbers>

#include "geometry/plate_packer.hpp"
#include "tests/geometry/design_test_chain.hpp"

namespace zipfab::geometry {
namespace {

TEST(Pack, EverySegmentLiesInsideTheBedAndNoneOverlap) {
  const test::BuiltChain b(test::circular_arc(500, std::numbers::pi * 0.8, 12), 0);
  const BedArea bed{240, 200};
  const double margin = 5, gap = 5;
  const auto segments = ChainSegmenter::segment(b.flat, bed, 0.8, 8);
  std::vector<std::vector<Point2>> outlines;
  for (const auto& s : segments) {
    std::vector<Point2> points;
    for (int i : s.teeth)
      for (const auto& polygon : b.flat.teeth()[i].footprint())
        points.insert(points.end(), polygon.begin(), polygon.end());
    for (const auto& polygon : s.mesh_area)
      points.insert(points.end(), polygon.begin(), polygon.end());
    outlines.push_back(points);
  }
  const auto plates = PlatePacker::pack(outlines, bed, margin, gap);
  ASSERT_FALSE(plates.empty());
  std::vector<int> placed(segments.size(), 0);
  std::size_t boxes_area_sum = 0;
  for (const auto& plate : plates) {
    for (const auto& p : plate.placements) {
      ++placed[p.segment];
      for (const auto& q : outlines[p.segment]) {
        const Point2 r = p.transform.apply(q);
        EXPECT_GE(r.x, margin - 1e-6);
        EXPECT_GE(r.y, margin - 1e-6);
        EXPECT_LE(r.x, margin + bed.width + 1e-6);
        EXPECT_LE(r.y, margin + bed.depth + 1e-6);
      }
      // The transform is rigid: distances are kept.
      const Point2 a = outlines[p.segment].front(), c = outlines[p.segment].back();
      const Point2 ta = p.transform.apply(a), tc = p.transform.apply(c);
      EXPECT_NEAR(std::hypot(ta.x - tc.x, ta.y - tc.y), std::hypot(a.x - c.x, a.y - c.y), 1e-9);
    }
    for (std::size_t i = 0; i < plate.placements.size(); ++i)
      for (std::size_t j = i + 1; j < plate.placements.size(); ++j)
        EXPECT_FALSE(plate.placements[i].box.overlaps(plate.placements[j].box, gap - 1e-6))
            << "plate " << plate.number;
    ++boxes_area_sum;
  }
  for (int count : placed) EXPECT_EQ(count, 1);
  // Short segments share plates.
  EXPECT_LT(plates.size(), segments.size());
}

}  // namespace
}  // namespace zipfab::geometry
