// PlatePacker: items placed on as few plates (bed- or sheet-sized) as it can, each turned to its
// smallest fitting box and then shelf-packed, 90° turns allowed.
#pragma once

#include <vector>

#include "geometry/bed_fit.hpp"
#include "geometry/design_error.hpp"
#include "geometry/plate_item.hpp"

namespace zipfab::geometry {

struct Placement {
  int item = 0;      // index into the items
  Rigid2 transform;  // flat layout -> bed coordinates (mm, with the margins)
  Box2 box;          // on the bed
};

struct Plate {
  int number = 0;  // 1-based
  std::vector<Placement> placements;
};

class PlatePacker {
 public:
  // Items keep `gap` mm between their boxes; the bed's usable area starts at (margin, margin).
  // First-fit decreasing by depth onto shelves; placements in item order. DesignError naming
  // the item's label when one does not fit even alone.
  static std::vector<Plate> pack(const std::vector<PlateItem>& items, BedArea bed, double margin,
                                 double gap);
};

}  // namespace zipfab::geometry
