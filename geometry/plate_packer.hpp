// PlatePacker: segments placed on as few plates (bed-sized prints) as it can, each turned to its
// smallest fitting box and then shelf-packed, 90° turns allowed.
#pragma once

#include <vector>

#include "geometry/chain_segmenter.hpp"

namespace zipfab::geometry {

struct Placement {
  int segment = 0;   // index into the segments
  Rigid2 transform;  // flat layout -> bed coordinates (mm, with the margins)
  Box2 box;          // on the bed
};

struct Plate {
  int number = 0;  // 1-based
  std::vector<Placement> placements;
};

class PlatePacker {
 public:
  // `outlines[k]`: every point of segment k (teeth and mesh strip), flat coordinates.
  // Segments keep `gap` mm between their boxes; the bed's usable area starts at
  // (margin, margin). First-fit decreasing by height onto shelves.
  static std::vector<Plate> pack(const std::vector<std::vector<Point2>>& outlines, BedArea bed,
                                 double margin, double gap);
};

}  // namespace zipfab::geometry
