// PathOrder: puts a layer's paths in a print order that keeps travel short.
#pragma once

#include <vector>

#include "geometry/toolpath.hpp"
#include "geometry/toolpath_generator.hpp"

namespace zipfab::geometry {

class PathOrder {
 public:
  // Islands nearest-first from the nozzle; inside an island the walls from the innermost to the
  // outer wall (each loop started at its vertex nearest the nozzle), then gap fill, skin and
  // infill lines, each taken from its end nearest the nozzle. `position` is where the nozzle
  // is on entry and where the last path ends on return.
  static std::vector<ExtrusionPath> order(std::vector<IslandToolpaths>&& islands, Point2& position);

  // Nearest-neighbour ordering of open lines (reversing those entered at their far end).
  static void order_lines(std::vector<ExtrusionPath>& lines, Point2& position,
                          std::vector<ExtrusionPath>& out);
  // Nearest-first closed loops, each rotated to start at its vertex nearest the nozzle.
  static void order_loops(std::vector<ExtrusionPath>& loops, Point2& position,
                          std::vector<ExtrusionPath>& out);
};

}  // namespace zipfab::geometry
