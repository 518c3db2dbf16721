// PathSimplifier: fewer, longer segments for the sliced outlines, within a tolerance, so that
// the serial link carries a curve as fast as the head prints it (issue 17). The walls, skin,
// infill and gap fill are all cut from the simplified outline, so a wall lies within the
// deviation of the wall the unsimplified outline would give.
#pragma once

#include <cstddef>
#include <vector>

#include "geometry/clipper_units.hpp"
#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

class PathSimplifier {
 public:
  // resolution_mm: only a vertex next to a segment shorter than this may go (longer segments are
  // the part's own facets and stay), unless it lies on the line of its neighbours.
  // deviation_mm: no point of the simplified path is farther than this from the original path,
  // nor the other way round. Either at 0 turns simplification off.
  PathSimplifier(double resolution_mm, double deviation_mm)
      : resolution_mm_(resolution_mm), deviation_mm_(deviation_mm) {}

  bool enabled() const { return resolution_mm_ > 0 && deviation_mm_ > 0; }

  // Keeps the first and last point of an open path.
  std::vector<Point2> open(const std::vector<Point2>& points) const;
  // A loop (points.front() is not repeated at the end).
  std::vector<Point2> closed(const std::vector<Point2>& points) const;
  ClipperLib::Path closed(const ClipperLib::Path& loop) const;
  // Every contour and hole of each island.
  void simplify(std::vector<Island>& islands) const;

 private:
  struct Run {
    std::size_t end = 0;        // index of the last point of the chord
    double mean_offset_mm = 0;  // of the replaced points from the chord, to its left
  };
  bool removable(const std::vector<Point2>& points, std::size_t k) const;
  // The chords of an open path, from its first point to its last.
  std::vector<Run> runs(const std::vector<Point2>& points) const;
  void keep_within_deviation(const std::vector<Point2>& points, const std::vector<Run>& chords,
                             std::vector<Point2>& out) const;

  double resolution_mm_;
  double deviation_mm_;
};

}  // namespace zipfab::geometry
