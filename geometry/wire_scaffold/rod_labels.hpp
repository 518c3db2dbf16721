// RodLabels: labels.svg, one tag per rod to print on paper (A4 at 1:1, in mm), cut out and wrap
// round the rod as a flag: which rod, the connectors it joins and the length to cut it to.
#pragma once

#include <string>
#include <vector>

#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

class RodLabels {
 public:
  static constexpr double tag_width_mm = 60, tag_height_mm = 24;  // each tag's cut outline
  static constexpr int columns = 3;                               // on a 210 mm wide sheet

  // `cut_length_mm` has one length per rod.
  static std::string render(const std::string& title, const FrameModel& model,
                            const std::vector<double>& cut_length_mm);
};

}  // namespace zipfab::geometry::wire_scaffold
