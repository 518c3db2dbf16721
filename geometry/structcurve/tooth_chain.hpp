// ToothChain: a template's teeth laid along a curve at uniform arc length, both chains, with the
// curvature check and the assembled 3D shape.
#pragma once

#include <vector>

#include "geometry/structcurve/curvature_limit.hpp"
#include "geometry/structcurve/curve_frames.hpp"
#include "geometry/structcurve/design.hpp"
#include "geometry/structcurve/tooth_template.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::structcurve {

struct ChainTooth {
  int index = 0;     // assembly order, 0-based (tooth i swings in about its pivot after i-1)
  int chain = 0;     // 0 = A, 1 = B
  double s = 0;      // arc length of its pivot
  CurveFrame frame;  // at s
  Vec3 pivot;        // e_i in space, on its chain's attachment line
};

// The largest bend of the occupied part of the curve, and where.
struct CurvatureSummary {
  double max_curvature = 0;
  double max_curvature_s = 0;
  double max_in_plane = 0, max_in_plane_s = 0;
  double max_out_of_plane = 0, max_out_of_plane_s = 0;
  double max_twist = 0, max_twist_s = 0;
};

class ToothChain {
 public:
  // Fits as many teeth as the arc length holds (each tooth's extent inside the curve), centred.
  // DesignError when the curve holds fewer than three teeth.
  static ToothChain lay_out(const ToothTemplate& tooth_template, const CurveFrames& frames);

  const ToothTemplate& tooth_template() const { return *template_; }
  const CurveFrames& frames() const { return *frames_; }
  const std::vector<ChainTooth>& teeth() const { return teeth_; }
  std::size_t size() const { return teeth_.size(); }
  std::size_t count_in_chain(int chain) const;
  double start() const { return s0_; }  // arc length of tooth 0's pivot; tooth i at start + i·pitch

  CurvatureSummary curvature_summary() const;
  // Throws DesignError naming the arc length, the nearest control point and the limit when the
  // curve bends or twists more than the template allows where the teeth are.
  void check_curvature(const CurvatureLimits& limits, const Design& design) const;

  // A point of the straight template layout (u, v) at height w, carried to the frame at arc
  // length start + u: c + v·N_Z + w·W.
  Vec3 place(Point2 q, double w) const;
  // The teeth as they stand: bodies mapped point by point, pegs moved rigidly with the frame at
  // their base. `cleared`: with the tolerance gaps (the printed teeth).
  TriangleMesh assembled_mesh(bool cleared = true) const;

 private:
  const ToothTemplate* template_ = nullptr;
  const CurveFrames* frames_ = nullptr;
  double s0_ = 0;
  double occupied_begin_ = 0, occupied_end_ = 0;
  std::vector<ChainTooth> teeth_;
};

}  // namespace zipfab::geometry::structcurve
