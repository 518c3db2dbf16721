// LayerSlowdown: how much the G-code writer slows one layer's extrusions, for cooling and for the
// serial link.
#pragma once

#include <cstddef>
#include <functional>

#include "geometry/toolpath.hpp"

namespace zipfab::printer {

// The factors a layer's extrusion speeds are slowed by (1 = not at all):
// - cooling: a layer that would print in less than min_layer_time_s is slowed to take that
//   long, never below min_print_speed_mm_s, as PrusaSlicer's slowdown_below_layer_time and
//   Cura's cool_min_layer_time do;
// - the link: a layer whose lines would come faster than link_line_rate_percent of what the
//   serial link carries one at a time (a cone's tip: 40 lines in 0.3 s at 10 mm/s) is slowed
//   until they do not, below min_print_speed_mm_s if need be, so the planner never runs dry.
struct LayerSlowdown {
  struct Rules {
    double min_layer_time_s = 0;  // 0: no cooling slow-down
    double travel_speed_mm_s = 150;
    double link_lines_s = 0;  // 0: no link limit
  };

  double cooling = 1, link = 1;

  // The speed a path of `feature_mm_s` is written at.
  double speed(double feature_mm_s, double min_mm_s) const;

  // `speed_of(i)`: path i's extrusion speed before any slow-down; `moves_of(i)`: the extrusion
  // lines it is written in (its segments, or fewer with arcs). Each path adds three lines more
  // (travel, retraction, unretraction), each layer three (Z, G92 E0, fan or temperature).
  static LayerSlowdown of(const geometry::LayerToolpaths& layer,
                          const std::function<double(std::size_t)>& speed_of,
                          const std::function<std::size_t(std::size_t)>& moves_of,
                          const Rules& rules);
};

}  // namespace zipfab::printer
