#include "geometry/plate_packer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace zipfab::geometry {

namespace {

struct Item {
  int index = 0;
  Rigid2 turn;  // flat -> box at the origin, width along x
  double width = 0, depth = 0;
};

struct Shelf {
  double y = 0, depth = 0, x = 0;
};

struct Bin {
  std::vector<Shelf> shelves;
  double used_depth = 0;
  Plate plate;
};

// The item in its smallest box, turned so that its long side lies along the bed's longer side
// when that fits (shelves stay shallow), at the origin.
Item laid_flat(const PlateItem& plate_item, int index, BedArea bed) {
  const std::vector<Point2> outline = plate_item.extent();
  const Fit f = BedFit::fit(outline, bed);
  if (!f.fits)
    throw DesignError(
        fmt::format("{} does not fit the bed ({:.0f} × {:.0f} mm after margins)",
                    plate_item.label.empty() ? fmt::format("item {}", index + 1) : plate_item.label,
                    bed.width, bed.depth));
  double angle = f.angle;
  double w = f.width, d = f.depth;
  const bool bed_wide = bed.width >= bed.depth;
  if ((bed_wide && d > w && d <= bed.width && w <= bed.depth) ||
      (!bed_wide && w > d && d <= bed.width && w <= bed.depth)) {
    angle += std::numbers::pi / 2;
    std::swap(w, d);
  }
  Rigid2 rotate{std::cos(angle), std::sin(angle), 0, 0};
  Box2 box;
  for (const auto& p : outline) box.add(rotate.apply(p));
  rotate.tx = -box.min_x;
  rotate.ty = -box.min_y;
  Item item;
  item.index = index;
  item.turn = rotate;
  item.width = box.width();
  item.depth = box.height();
  return item;
}

// The item with its box's corner at (x, y) on the bed's usable area.
Placement placed_at(const Item& item, double x, double y, double margin) {
  Placement p;
  p.item = item.index;
  p.transform = item.turn.then(Rigid2::translation(margin + x, margin + y));
  p.box = {margin + x, margin + y, margin + x + item.width, margin + y + item.depth, false};
  return p;
}

// On an open shelf of the bin, or on a new shelf above its last one; false when neither fits.
bool place_in(Bin& bin, const Item& item, BedArea bed, double margin, double gap) {
  for (auto& shelf : bin.shelves)
    if (item.depth <= shelf.depth + 1e-9 && shelf.x + item.width <= bed.width + 1e-9) {
      bin.plate.placements.push_back(placed_at(item, shelf.x, shelf.y, margin));
      shelf.x += item.width + gap;
      return true;
    }
  const double y = bin.shelves.empty() ? 0 : bin.used_depth + gap;
  if (y + item.depth > bed.depth + 1e-9 || item.width > bed.width + 1e-9) return false;
  bin.shelves.push_back({y, item.depth, item.width + gap});
  bin.used_depth = y + item.depth;
  bin.plate.placements.push_back(placed_at(item, 0, y, margin));
  return true;
}

// In the first bin that takes it as it lies, or turned by 90° (if that still fits the bed).
bool place_in_any(std::vector<Bin>& bins, const Item& item, BedArea bed, double margin,
                  double gap) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    Item it = item;
    if (attempt == 1) {
      if (item.depth > bed.width || item.width > bed.depth) return false;
      const Rigid2 quarter{0, 1, item.depth, 0};  // (x, y) -> (depth - y, x)
      it.turn = item.turn.then(quarter);
      std::swap(it.width, it.depth);
    }
    for (auto& bin : bins)
      if (place_in(bin, it, bed, margin, gap)) return true;
  }
  return false;
}

}  // namespace

std::vector<Plate> PlatePacker::pack(const std::vector<PlateItem>& plate_items, BedArea bed,
                                     double margin, double gap) {
  std::vector<Item> items;
  for (std::size_t k = 0; k < plate_items.size(); ++k)
    items.push_back(laid_flat(plate_items[k], static_cast<int>(k), bed));
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.depth > b.depth; });

  std::vector<Bin> bins;
  for (const Item& item : items) {
    if (place_in_any(bins, item, bed, margin, gap)) continue;
    Bin bin;
    bin.shelves.push_back({0, item.depth, item.width + gap});
    bin.used_depth = item.depth;
    bin.plate.placements.push_back(placed_at(item, 0, 0, margin));
    bins.push_back(std::move(bin));
  }
  std::vector<Plate> plates;
  for (auto& bin : bins) {
    bin.plate.number = static_cast<int>(plates.size() + 1);
    std::sort(bin.plate.placements.begin(), bin.plate.placements.end(),
              [](const Placement& a, const Placement& b) { return a.item < b.item; });
    plates.push_back(std::move(bin.plate));
  }
  return plates;
}

}  // namespace zipfab::geometry
