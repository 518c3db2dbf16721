// LayoutSvg: the plates' flat layouts as one SVG: bed outline and margins, the mesh area to
// cover, every tooth with its number, every segment with its number and tooth range.
#pragma once

#include <string>
#include <vector>

#include "geometry/chain_segmenter.hpp"
#include "geometry/plate_packer.hpp"

namespace zipfab::geometry {

struct SvgBed {
  double width = 0, depth = 0, margin = 0;
};

class LayoutSvg {
 public:
  // `teeth[i]` are the printed outlines of tooth i in flat coordinates.
  static std::string render(const std::string& title, const std::vector<Plate>& plates,
                            const std::vector<Segment>& segments,
                            const std::vector<Polygons2>& teeth,
                            const std::vector<Point2>& tooth_labels, SvgBed bed);
};

}  // namespace zipfab::geometry
