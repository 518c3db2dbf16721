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

}  // namespace

std::vector<Plate> PlatePacker::pack(const std::vector<PlateItem>& plate_items, BedArea bed,
                                     double margin, double gap) {
  std::vector<Item> items;
  for (std::size_t k = 0; k < plate_items.size(); ++k) {
    const std::vector<Point2> outline = plate_items[k].extent();
    const Fit f = BedFit::fit(outline, bed);
    if (!f.fits)
      throw DesignError(fmt::format(
          "{} does not fit the bed ({:.0f} × {:.0f} mm after margins)",
          plate_items[k].label.empty() ? fmt::format("item {}", k + 1) : plate_items[k].label,
          bed.width, bed.depth));
    Item item;
    item.index = static_cast<int>(k);
    // Lie long side along the bed's longer side when that fits: shelves stay shallow.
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
    item.turn = rotate;
    item.width = box.width();
    item.depth = box.height();
    items.push_back(item);
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.depth > b.depth; });

  std::vector<Bin> bins;
  for (const Item& item : items) {
    bool placed = false;
    for (int attempt = 0; attempt < 2 && !placed; ++attempt) {
      // Second attempt: the item turned by 90°, if that still fits the bed.
      Item it = item;
      if (attempt == 1) {
        if (item.depth > bed.width || item.width > bed.depth) break;
        const Rigid2 quarter{0, 1, item.depth, 0};  // (x, y) -> (depth - y, x)
        it.turn = item.turn.then(quarter);
        std::swap(it.width, it.depth);
      }
      for (auto& bin : bins) {
        for (auto& shelf : bin.shelves)
          if (it.depth <= shelf.depth + 1e-9 && shelf.x + it.width <= bed.width + 1e-9) {
            Placement p;
            p.item = it.index;
            p.transform = it.turn.then(Rigid2::translation(margin + shelf.x, margin + shelf.y));
            p.box = {margin + shelf.x, margin + shelf.y, margin + shelf.x + it.width,
                     margin + shelf.y + it.depth, false};
            bin.plate.placements.push_back(p);
            shelf.x += it.width + gap;
            placed = true;
            break;
          }
        if (placed) break;
        const double y = bin.shelves.empty() ? 0 : bin.used_depth + gap;
        if (y + it.depth <= bed.depth + 1e-9 && it.width <= bed.width + 1e-9) {
          bin.shelves.push_back({y, it.depth, 0});
          bin.used_depth = y + it.depth;
          auto& shelf = bin.shelves.back();
          Placement p;
          p.item = it.index;
          p.transform = it.turn.then(Rigid2::translation(margin, margin + y));
          p.box = {margin, margin + y, margin + it.width, margin + y + it.depth, false};
          bin.plate.placements.push_back(p);
          shelf.x = it.width + gap;
          placed = true;
          break;
        }
      }
    }
    if (!placed) {
      Bin bin;
      bin.shelves.push_back({0, item.depth, item.width + gap});
      bin.used_depth = item.depth;
      Placement p;
      p.item = item.index;
      p.transform = item.turn.then(Rigid2::translation(margin, margin));
      p.box = {margin, margin, margin + item.width, margin + item.depth, false};
      bin.plate.placements.push_back(p);
      bins.push_back(std::move(bin));
    }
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
