// CurveFrames: the tooth frames along a spline (tangent T, tooth normal N_Z, pivot axis W).
#pragma once

#include <vector>

#include "geometry/structcurve/bezier_spline.hpp"

namespace zipfab::geometry::structcurve {

// The frame of a tooth at arc length s. N_Z spans the zipper plane with T; W = T × N_Z is the
// direction of the pivot axes.
struct CurveFrame {
  double s = 0;
  Vec3 origin;
  Vec3 tangent;           // T
  Vec3 normal;            // N_Z: the reference normal turned by θ about T
  Vec3 binormal;          // W = T × N_Z
  Vec3 reference_normal;  // θ = 0: the Frenet normal where it is defined (sign kept continuous)
  double theta_deg = 0;
  double curvature = 0;               // 1/mm, |dT/ds|
  double curvature_in_plane = 0;      // dT/ds · N_Z: bending within the zipper plane
  double curvature_out_of_plane = 0;  // dT/ds · W: bending out of it
  double twist_rate = 0;              // rad/mm: how fast N_Z turns about T relative to a
                                      // rotation-minimising frame
  bool frenet = false;    // true where the curvature defines the normal; false on straight
                          // runs, where the rotation-minimising frame carries it
  bool reversed = false;  // the reference normal is -N_F: past an inflection, where the Frenet
                          // normal flips and ours does not
};

class CurveFrames {
 public:
  // Curvature below this is treated as straight: the Frenet normal is noise there.
  static constexpr double straight_curvature = 1e-5;

  // Samples a rotation-minimising frame (double reflection, Wang et al. 2008) every `step` mm of
  // arc length, and the angle from it to the Frenet normal where that is defined; across
  // straight runs and inflections the angle is interpolated linearly in arc length, so the
  // teeth neither flip nor spin. θ (one per control point) is interpolated linearly in arc
  // length between the control points' arc lengths.
  CurveFrames(const BezierSpline& spline, std::vector<double> theta_deg, double step = 0.5);

  CurveFrame at(double s) const;
  double theta_deg_at(double s) const;
  double length() const { return spline_.length(); }
  const BezierSpline& spline() const { return spline_; }

  // Sampled frames (every step), for limits and reports.
  const std::vector<CurveFrame>& samples() const { return samples_; }

 private:
  const BezierSpline& spline_;
  std::vector<double> theta_knots_s_;
  std::vector<double> theta_deg_;
  double step_ = 0.5;
  std::vector<CurveFrame> samples_;
  std::vector<Vec3> rmf_;      // rotation-minimising normal at each sample
  std::vector<double> alpha_;  // angle from rmf_ to the reference normal, about T
  std::vector<bool> defined_;  // Frenet normal defined at the sample
};

}  // namespace zipfab::geometry::structcurve
