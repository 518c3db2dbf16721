#include "geometry/travel_area.hpp"

#include <gtest/gtest.h>

using namespace zipfab::geometry;

namespace {
ClipperLib::Path rectangle(double x0, double y0, double x1, double y1, bool hole) {
  ClipperLib::Path ring{{to_units(x0), to_units(y0)},
                        {to_units(x1), to_units(y0)},
                        {to_units(x1), to_units(y1)},
                        {to_units(x0), to_units(y1)}};
  if (hole) std::reverse(ring.begin(), ring.end());
  return ring;
}
}  // namespace

TEST(TravelArea, SegmentsInsideOutsideAndAcrossAHole) {
  // A 20 x 10 plate with a 4 x 4 hole in its middle.
  const TravelArea area(Island{rectangle(0, 0, 20, 10, false), rectangle(8, 3, 12, 7, true)});
  EXPECT_TRUE(area.contains_point({1, 1}));
  EXPECT_FALSE(area.contains_point({10, 5}));  // in the hole
  EXPECT_FALSE(area.contains_point({25, 5}));
  EXPECT_TRUE(area.contains_segment({1, 1}, {19, 2}));   // below the hole
  EXPECT_FALSE(area.contains_segment({1, 5}, {19, 5}));  // through the hole
  EXPECT_FALSE(area.contains_segment({1, 5}, {25, 5}));  // leaves the plate
  EXPECT_FALSE(area.contains_segment({1, 1}, {1, 10}));  // ends on the edge
  EXPECT_FALSE(TravelArea(Island{}).contains_segment({0, 0}, {1, 1}));
}

TEST(TravelArea, ConcaveOutlineIsNotShortcut) {
  // An L: travel across the missing corner leaves the part even though both ends are inside.
  ClipperLib::Path l_shape{{to_units(0), to_units(0)},  {to_units(10), to_units(0)},
                           {to_units(10), to_units(2)}, {to_units(2), to_units(2)},
                           {to_units(2), to_units(10)}, {to_units(0), to_units(10)}};
  const TravelArea area(Island{l_shape});
  EXPECT_TRUE(area.contains_segment({1, 9}, {1, 1}));
  EXPECT_TRUE(area.contains_segment({1, 1}, {9, 1}));
  EXPECT_FALSE(area.contains_segment({1, 9}, {9, 1}));
}
