// RodBuckling: Euler buckling of each rod in compression, which the paper's stress check does not
// cover: a slender rod bows out long before its axial stress nears yield. Each rod is taken as
// pinned at both ends (effective length factor 1): a press-fit connector does not hold a rod's
// end against turning the way a welded joint would, so that is the safe side.
#pragma once

#include <vector>

#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"

namespace zipfab::geometry::wire_scaffold {

struct RodBuckling {
  int rod = 0;
  double compression_N = 0;  // 0 for a rod in tension
  double critical_N = 0;     // π² E I / L²
  double ratio() const { return critical_N > 0 ? compression_N / critical_N : 0; }

  // One per rod, in rod order.
  static std::vector<RodBuckling> of(const FrameModel& model, const FrameSolution& solution);
};

}  // namespace zipfab::geometry::wire_scaffold
