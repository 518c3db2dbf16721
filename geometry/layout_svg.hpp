// LayoutSvg: the plates' layouts as one SVG: each bed with its margins, every item's numbered
// outlines, the mesh area to cover and the item's label, under a title line and over a legend.
#pragma once

#include <string>
#include <vector>

#include "geometry/plate_item.hpp"
#include "geometry/plate_packer.hpp"

namespace zipfab::geometry {

struct SvgBed {
  double width = 0, depth = 0, margin = 0;
};

// What the kind writes around the plates.
struct LayoutText {
  std::string title;    // the design's name
  std::string caption;  // after "N plates, ": "14 segments"
  std::string legend;   // one line under the plates: what the colours and numbers mean
};

class LayoutSvg {
 public:
  // `items[placement.item]` in flat coordinates; each placement's transform puts it on its bed.
  static std::string render(const LayoutText& text, const std::vector<Plate>& plates,
                            const std::vector<PlateItem>& items, SvgBed bed);
};

}  // namespace zipfab::geometry
