// ArcFitter: replaces runs of short segments that lie on a circle by one arc (G2/G3), within a
// tolerance, as PrusaSlicer 2.6's arc_fitting and ArcWelder do (issue 17): one line on the
// serial link instead of dozens.
#pragma once

#include <span>
#include <vector>

#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

// One move of a fitted path: a straight segment or an arc, to `end`.
struct FittedMove {
  Point2 end;
  bool arc = false;
  Point2 centre;           // arcs: the circle's centre (absolute, mm)
  bool clockwise = false;  // arcs: G2 (clockwise) or G3
  double length_mm = 0;    // the segment's length, or the arc's
};

struct ArcFitOptions {
  // Every point of the original segments is within this of the arc, and every point of the
  // chords the firmware cuts the arc into is within this of the original segments.
  double deviation_mm = 0.025;
  std::size_t min_segments = 3;  // an arc replaces at least this many segments
  double min_radius_mm = 0.5;    // tighter curves stay segments (the nozzle is 0.4 mm wide)
  double max_radius_mm = 2000;   // flatter ones are straight lines to the firmware anyway
  // The firmware's own segmenting (Marlin 2.1: MAX_ARC_SEGMENT_MM 1, MIN_CIRCLE_SEGMENTS 72):
  // its chords cut inside the arc by their sagitta, which the tolerance leaves room for where
  // the original path runs outside the arc.
  double firmware_segment_mm = 1.0;
  int firmware_circle_segments = 72;
  // Coordinates are written to this grid (0.001 mm): the centre is rounded to it before the
  // arc is checked, so the arc that is checked is the one the firmware will draw.
  double grid_mm = 0.001;
};

class ArcFitter {
 public:
  explicit ArcFitter(ArcFitOptions options) : options_(options) {}

  // The moves from points.front() through every later point (a closed path: the caller repeats
  // the first point at the end). A path of straight segments only comes back unchanged.
  std::vector<FittedMove> fit(std::span<const Point2> points) const;

  const ArcFitOptions& options() const { return options_; }

 private:
  struct Circle {
    Point2 centre;
    double radius = 0;
    bool clockwise = false;
    double sweep = 0;  // radians, > 0
  };
  // The arc from points[first] to points[last] through the middle point, if every segment in
  // between stays within the tolerance.
  bool fits(std::span<const Point2> points, std::size_t first, std::size_t last,
            Circle& circle) const;
  double firmware_sagitta_mm(double radius, double sweep) const;

  ArcFitOptions options_;
};

}  // namespace zipfab::geometry
