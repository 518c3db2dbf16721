// ChainSegmenter: each chain of the flat layout cut into segments that fit the bed; a segment
// whose layout overlaps itself is halved until none does.
#pragma once

#include <vector>

#include "geometry/bed_fit.hpp"
#include "geometry/structcurve/chain_flattening.hpp"

namespace zipfab::geometry::structcurve {

struct Segment {
  int number = 0;          // 1-based, in assembly order (by first tooth)
  int chain = 0;           // 0 = A, 1 = B
  std::vector<int> teeth;  // flat-chain indices, consecutive teeth of the chain
  int halvings = 0;        // times this segment's range was halved for overlapping itself
  Polygons2 mesh_area;     // the mesh strip under its feet, flat coordinates
  int first() const { return teeth.front(); }
  int last() const { return teeth.back(); }
};

class ChainSegmenter {
 public:
  // Greedy along each chain: a segment grows while it fits the bed at some rotation (and has at
  // most `max_teeth` teeth, 0 = no limit); the chain's teeth are then shared evenly among that
  // many segments where those fit too. Then each is halved, repeatedly, while two of its teeth
  // that are not neighbours come closer than the tolerance. DesignError when a single tooth does
  // not fit.
  static std::vector<Segment> segment(const FlatChain& flat, BedArea bed, double tolerance,
                                      int max_teeth = 0);
  // The most teeth of one chain any segment can take (the longest greedy segment).
  static int longest_fit(const FlatChain& flat, BedArea bed);

  static bool self_intersects(const FlatChain& flat, const std::vector<int>& teeth,
                              double tolerance);
};

}  // namespace zipfab::geometry::structcurve
