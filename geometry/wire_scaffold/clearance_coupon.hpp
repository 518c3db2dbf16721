// ClearanceCoupon: the printed test bar that calibrates a scaffold's fit clearance (spec 001 §5):
// one through bore per clearance, d + 0.00 … d + 0.30 mm in 0.05 mm steps, as tall as a
// connector's socket. Bore k has k notches in the bar's front edge below it (the first none), so
// the printed bar names each bore without a label to read.
#pragma once

#include <vector>

#include "geometry/plate_item.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::wire_scaffold {

struct ClearanceCoupon {
  double rod_diameter_mm = 0;
  double wall_mm = 0;                            // around each bore, as the connectors' sleeves
  double height_mm = 0;                          // the connectors' socket depth
  std::vector<double> clearances_mm;             // one bore each, left to right
  std::vector<double> bore_x_mm;                 // bore centres along the bar, y = 0
  double length_mm = 0, depth_mm = 0;            // the bar's footprint, from (0, -depth/2)
  static constexpr double notch_mm = 1.0;        // each notch's width and depth
  static constexpr double notch_pitch_mm = 1.8;  // between two notches of one bore

  // The spec's steps for rods of diameter d (wall and height as connector_specs gives them).
  static ClearanceCoupon for_rod(double rod_diameter_mm);
  // The bar's outline with its bores and notches, flat coordinates (mm).
  Polygons2 outline() const;
  // The bar as a closed solid standing on z = 0, named `source`.
  TriangleMesh mesh(const std::string& source) const;
  // The bar as a plate item, labelled with its rod diameter and clearances.
  PlateItem item() const;
};

}  // namespace zipfab::geometry::wire_scaffold
