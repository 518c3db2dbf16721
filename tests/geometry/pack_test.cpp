// PlatePacker on generic items: inside the bed, apart by the gap, rigidly moved, each once.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/plate_packer.hpp"

namespace zipfab::geometry {
namespace {

// A w × d rectangle turned by `angle_deg` (as a kind might hand over a piece), one piece.
PlateItem rectangle_item(double w, double d, double angle_deg, const std::string& label) {
  const double a = angle_deg * std::numbers::pi / 180;
  const Rigid2 turn{std::cos(a), std::sin(a), 3, -7};
  PlateItem item;
  item.pieces.push_back({poly::transformed({poly::rectangle(0, 0, w, d)}, turn), {0, 0}, "1"});
  item.label = label;
  return item;
}

TEST(Pack, EveryItemLiesInsideTheBedAndNoneOverlap) {
  const BedArea bed{240, 200};
  const double margin = 5, gap = 5;
  std::vector<PlateItem> items;
  for (int k = 0; k < 14; ++k)
    items.push_back(rectangle_item(40 + 11 * (k % 5), 20 + 7 * (k % 3), 17.0 * k,
                                   "item " + std::to_string(k + 1)));
  const auto plates = PlatePacker::pack(items, bed, margin, gap);
  ASSERT_FALSE(plates.empty());
  std::vector<int> placed(items.size(), 0);
  for (const auto& plate : plates) {
    for (std::size_t i = 0; i + 1 < plate.placements.size(); ++i)
      EXPECT_LT(plate.placements[i].item, plate.placements[i + 1].item);  // in item order
    for (const auto& p : plate.placements) {
      ++placed[static_cast<std::size_t>(p.item)];
      const auto extent = items[static_cast<std::size_t>(p.item)].extent();
      for (const auto& q : extent) {
        const Point2 r = p.transform.apply(q);
        EXPECT_GE(r.x, margin - 1e-6);
        EXPECT_GE(r.y, margin - 1e-6);
        EXPECT_LE(r.x, margin + bed.width + 1e-6);
        EXPECT_LE(r.y, margin + bed.depth + 1e-6);
        EXPECT_GE(r.x, p.box.min_x - 1e-6);
        EXPECT_LE(r.x, p.box.max_x + 1e-6);
      }
      // The transform is rigid: the rectangle keeps its sides.
      const Point2 a = p.transform.apply(extent[0]), b = p.transform.apply(extent[1]);
      EXPECT_NEAR(std::hypot(a.x - b.x, a.y - b.y),
                  std::hypot(extent[0].x - extent[1].x, extent[0].y - extent[1].y), 1e-9);
    }
    for (std::size_t i = 0; i < plate.placements.size(); ++i)
      for (std::size_t j = i + 1; j < plate.placements.size(); ++j)
        EXPECT_FALSE(plate.placements[i].box.overlaps(plate.placements[j].box, gap - 1e-6))
            << "plate " << plate.number;
  }
  for (int count : placed) EXPECT_EQ(count, 1);
  // Small items share plates: 14 items of at most 84 × 34 mm take two or three 240 × 200 beds.
  EXPECT_LE(plates.size(), 3u);
}

TEST(Pack, TheMeshAreaMustFitToo) {
  PlateItem item = rectangle_item(100, 10, 0, "strip");
  item.mesh_area = {poly::rectangle(0, 0, 100, 210)};
  EXPECT_NO_THROW(PlatePacker::pack({item}, {220, 160}, 5, 5));
  try {
    PlatePacker::pack({item}, {200, 160}, 5, 5);
    FAIL() << "packed an item whose mesh area does not fit";
  } catch (const DesignError& error) {
    EXPECT_THAT(error.what(), ::testing::HasSubstr("strip does not fit the bed (200 × 160 mm"));
  }
}

}  // namespace
}  // namespace zipfab::geometry
