// CurvatureLimit: how tightly a template's chain may bend in its zipper plane, out of it, and
// twist, before teeth penetrate their neighbours' socket walls.
#pragma once

#include "geometry/structcurve/tooth_template.hpp"

namespace zipfab::geometry::structcurve {

struct CurvatureLimits {
  double in_plane = 0;      // 1/mm: the teeth follow this bend; their rigid pegs do not
  double out_of_plane = 0;  // 1/mm: printed flat, the teeth take this bend in their gaps
  double twist = 0;         // rad/mm about the tangent, also taken in the gaps
};

class CurvatureLimit {
 public:
  // In the plane: the chain is bent on an arc (bodies mapped to the arc's frame at their arc
  // length, pegs moved rigidly with the frame at their base) and the curvature found, by
  // bisection, at which the deepest penetration between neighbours reaches half the tolerance
  // (so at least half the printed gap is left at every socket).
  // Out of the plane and twist: flat teeth tilt against each other by the bend over the pitch;
  // the tolerance gaps allow tolerance / (pitch × height) (same-chain feet, tilting about a line
  // across the curve) and 2 × tolerance / (pitch × height) (pegs tilting in their sockets).
  static CurvatureLimits compute(const ToothTemplate& tooth_template);

  // Deepest penetration between neighbouring nominal teeth bent in the plane at `curvature`.
  static double in_plane_penetration(const ToothTemplate& tooth_template, double curvature);
};

}  // namespace zipfab::geometry::structcurve
