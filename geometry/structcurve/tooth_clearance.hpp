// ToothClearance: the tolerance gaps of the flat layout: each tooth minus its earlier neighbours
// inflated by the tolerance, slab by slab (Clipper).
#pragma once

#include "geometry/structcurve/chain_flattening.hpp"

namespace zipfab::geometry::structcurve {

class ToothClearance {
 public:
  // Neighbours: teeth within `window` places in assembly order whose outlines come near.
  // Processing in assembly order, each tooth loses what lies within the tolerance of the
  // already cleared ones, so every neighbouring pair ends at least `tolerance` apart (the
  // joints' gaps and whatever flattening made lean into each other).
  static void apply(FlatChain& flat, double tolerance, int window = 4);

  // Smallest distance between any two teeth of the set closer in assembly order than
  // `window` (for checks and tests); +inf for fewer than two.
  static double min_neighbour_distance(const std::vector<const FlatTooth*>& teeth, int window = 4);
};

}  // namespace zipfab::geometry::structcurve
