// CutSheet: pieces laid out on a sheet to cut: each piece's outline (layer CUT), its number and
// marks (ENGRAVE) and its fold lines (FOLD), in mm, with the cutter's kerf compensated.
#pragma once

#include <vector>

#include "geometry/design_error.hpp"
#include "geometry/polygon_ops.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

using Polyline2 = std::vector<Point2>;

struct CutPiece {
  int number = 0;                  // engraved on the piece, 1-based and unique on a design
  Polygons2 outline;               // closed boundaries at their nominal size (holes inside)
  std::vector<Polyline2> engrave;  // marks to engrave besides the number
  std::vector<Polyline2> fold;     // lines to fold along (scored, not cut through)
  Point2 label_at;                 // where the number is engraved
};

// The sheet stock and the cutter, from the settings (group `sheet`, docs/profiles.md).
struct SheetStock {
  double width = 600, depth = 400;  // mm
  double margin = 5;                // kept free along every edge
  double gap = 3;                   // between pieces (after kerf)
  double kerf = 0.15;               // width the cutter removes

  static SheetStock from(const profiles::Settings& settings);
};

struct CutSheet {
  int number = 0;  // 1-based
  SheetStock stock;
  std::vector<CutPiece> pieces;  // in sheet coordinates (origin at a corner, y up)

  // Lays the pieces out on as few sheets as the packer can, turned freely, their cut paths
  // `gap` apart and `margin` from the edges. DesignError naming a piece that does not fit.
  static std::vector<CutSheet> lay_out(const std::vector<CutPiece>& pieces, SheetStock stock);

  // The path the cutter follows around a piece: its outline grown by half the kerf (holes
  // shrunk by it); counter-clockwise outers, clockwise holes. Corners stay sharp (mitred) down
  // to 29°; sharper ones are squared off at 4 × kerf/2, which still clears the piece.
  Polygons2 cut_path(const CutPiece& piece) const;
  static Polygons2 kerf_path(const Polygons2& outline, double kerf);
  static constexpr double miter_limit = 4;
};

}  // namespace zipfab::geometry
