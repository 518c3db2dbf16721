// ChainFlattening: both chains' ribbon unrolled onto the bed (the triangle strip of consecutive
// pivots laid flat without distortion), every tooth carried onto it.
#pragma once

#include <vector>

#include "geometry/structcurve/tooth_chain.hpp"

namespace zipfab::geometry::structcurve {

struct FlatTooth {
  int index = 0;
  int chain = 0;
  Point2 pivot;                  // Q_i on the bed plane (before packing)
  double angle = 0;              // direction of the flat tangent at the pivot, radians
  std::vector<Polygons2> slabs;  // body (mapped) ∪ peg (rigid), per template slab
  Polygons2 outline;             // union over the slabs (kept up to date by update_outline)
  const Polygons2& footprint() const { return outline; }
  void update_outline();
};

class FlatChain {
 public:
  const std::vector<FlatTooth>& teeth() const { return teeth_; }
  std::vector<FlatTooth>& teeth() { return teeth_; }
  const ToothTemplate& tooth_template() const { return *template_; }
  // The flat frame field: a point (u, v) of the straight template layout on the bed.
  Point2 map(Point2 q) const;
  // The frame at template u: origin on the centre line and the tangent angle.
  void frame(double u, Point2& origin, double& angle) const;
  // The mesh strip of chain `chain` under teeth first … last (template u range of their feet).
  Polygons2 mesh_area(int chain, int first_tooth, int last_tooth) const;

 private:
  friend class ChainFlattening;
  const ToothTemplate* template_ = nullptr;
  std::vector<Point2> centres_;  // f_i
  std::vector<double> angles_;   // tangent angle at pivot i
  std::vector<FlatTooth> teeth_;
};

class ChainFlattening {
 public:
  // Consecutive pivots e_i, e_(i+1), e_(i+2) form triangles (two alternate on each attachment
  // line); laying them flat edge to edge keeps every pivot distance of the curve, so the spacing
  // of consecutive pivots on each attachment line is exactly the 3D spacing. The flat frame at
  // each pivot has its tangent along the other line's chord (e_(i-1) → e_(i+1)); between pivots
  // it turns at a constant rate. Tooth bodies are mapped point by point through that frame
  // field; pegs are moved rigidly with the frame at their base.
  static FlatChain flatten(const ToothChain& chain);
};

}  // namespace zipfab::geometry::structcurve
