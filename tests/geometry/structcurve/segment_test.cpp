#include <gtest/gtest.h>

#include <numbers>

#include "geometry/structcurve/chain_segmenter.hpp"
#include "tests/geometry/structcurve/design_test_chain.hpp"

namespace zipfab::geometry::structcurve {
namespace {

constexpr double pi = std::numbers::pi;

std::vector<const FlatTooth*> teeth_of(const FlatChain& flat, const Segment& s) {
  std::vector<const FlatTooth*> out;
  for (int i : s.teeth) out.push_back(&flat.teeth()[i]);
  return out;
}

TEST(Segment, LoopingSplineIsHalvedUntilNoSegmentOverlapsItself) {
  // θ 0 on a helix: the zipper plane follows the Frenet normal, so the flat layout curls with
  // radius (R² + c²) / R and comes back over itself after one turn, though in space the helix
  // climbs clear of itself.
  const test::BuiltChain b(test::helix(40, 12, 1.4, 28), 0);
  const BedArea bed{240, 200};
  const double tolerance = 0.8;
  // The whole of each chain fits the bed, so only the overlap can split it.
  ASSERT_TRUE(ChainSegmenter::self_intersects(
      b.flat,
      [&] {
        std::vector<int> a;
        for (const auto& t : b.flat.teeth())
          if (t.chain == 0) a.push_back(t.index);
        return a;
      }(),
      tolerance));
  const auto segments = ChainSegmenter::segment(b.flat, bed, tolerance);
  int halved = 0;
  for (const auto& s : segments) {
    EXPECT_FALSE(ChainSegmenter::self_intersects(b.flat, s.teeth, tolerance))
        << "segment " << s.number;
    halved += s.halvings > 0;
  }
  EXPECT_GT(halved, 0);
  // Every tooth is in exactly one segment, segments hold consecutive teeth of one chain.
  std::vector<int> seen(b.flat.teeth().size(), 0);
  for (const auto& s : segments) {
    for (std::size_t k = 0; k < s.teeth.size(); ++k) {
      ++seen[s.teeth[k]];
      EXPECT_EQ(b.flat.teeth()[s.teeth[k]].chain, s.chain);
      if (k) {
        EXPECT_EQ(s.teeth[k] - s.teeth[k - 1], 2);
      }
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
  // Numbered in assembly order.
  for (std::size_t k = 0; k < segments.size(); ++k) {
    EXPECT_EQ(segments[k].number, static_cast<int>(k + 1));
    if (k) {
      EXPECT_LT(segments[k - 1].first(), segments[k].first());
    }
  }
}

TEST(Segment, LongChainIsCutToFitTheBed) {
  const test::BuiltChain b(test::circular_arc(600, pi / 2, 8), 0);
  const BedArea bed{140, 120};
  const auto segments = ChainSegmenter::segment(b.flat, bed, 0.8);
  EXPECT_GT(segments.size(), 4u);
  for (const auto& s : segments) {
    std::vector<Point2> points;
    for (int i : s.teeth)
      for (const auto& polygon : b.flat.teeth()[i].footprint())
        points.insert(points.end(), polygon.begin(), polygon.end());
    EXPECT_TRUE(BedFit::fit(points, bed).fits) << s.number;
  }
  // With a cap the segments get shorter, never longer.
  for (const auto& s : ChainSegmenter::segment(b.flat, bed, 0.8, 3)) EXPECT_LE(s.teeth.size(), 3u);
}

TEST(Segment, NoTwoTeethOfASegmentAreCloserThanTheTolerance) {
  for (double tolerance : {0.6, 0.8, 1.2}) {
    const test::BuiltChain b(test::helix(90, 15, 0.5, 12), 60, "revolute-b", tolerance);
    for (const auto& s : ChainSegmenter::segment(b.flat, {240, 200}, tolerance)) {
      const auto teeth = teeth_of(b.flat, s);
      EXPECT_GE(ToothClearance::min_neighbour_distance(teeth, 1 << 20), tolerance - 1e-3)
          << "tolerance " << tolerance << " segment " << s.number;
    }
  }
}

TEST(Segment, FitFindsARotationThatFits) {
  // A 200 × 10 strip at 30° fits a 210 × 50 bed only once turned back.
  std::vector<Point2> strip;
  const double c = std::cos(pi / 6), s = std::sin(pi / 6);
  for (auto [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {200, 0}, {200, 10}, {0, 10}})
    strip.push_back({c * x - s * y, s * x + c * y});
  const Fit f = BedFit::fit(strip, {210, 50});
  ASSERT_TRUE(f.fits);
  EXPECT_NEAR(f.width * f.depth, 2000, 1e-6);
  EXPECT_FALSE(BedFit::fit(strip, {150, 150}).fits);
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
