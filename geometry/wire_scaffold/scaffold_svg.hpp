// ScaffoldSvg: scaffold.svg, the scaffold in three views (top, front, isometric), each rod coloured
// by its stress against yield (blue: unloaded, red: at yield, dark red past it), the connectors
// numbered, supports and loads marked, and the colour scale.
#pragma once

#include <string>

#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"

namespace zipfab::geometry::wire_scaffold {

class ScaffoldSvg {
 public:
  static std::string render(const std::string& title, const FrameModel& model,
                            const FrameSolution& solution, double yield_MPa);
  // "#rrggbb" for a stress as a fraction of yield: blue at 0, through white-ish green and
  // yellow, red at 1; beyond 1 a dark red that says "past yield".
  static std::string stress_colour(double fraction_of_yield);
};

}  // namespace zipfab::geometry::wire_scaffold
