// ToolpathGenerator: walls, skin, sparse infill and gap fill for the islands of one layer.
#pragma once

#include <vector>

#include "geometry/clipper_units.hpp"
#include "geometry/toolpath.hpp"
#include "profiles/region_rules.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::geometry {

struct ToolpathParams {
  double line_width = 0.4;
  double infill_density_percent = 20;
  double infill_angle_deg = 45;
  double infill_overlap_percent = 15;
  bool gap_fill = true;

  static ToolpathParams from(const profiles::Settings& settings);
};

// One island's paths by kind, before ordering.
struct IslandToolpaths {
  std::vector<std::vector<ExtrusionPath>> walls;  // walls[0]: the outer wall loops, then inward
  std::vector<ExtrusionPath> gap_fill;            // typed skin; width = the gap's line spacing
  std::vector<ExtrusionPath> skin;
  std::vector<ExtrusionPath> infill;
  Island outline;  // the island's contour and holes: travel that stays inside needs no retraction
};

class ToolpathGenerator {
 public:
  explicit ToolpathGenerator(const ToolpathParams& params) : params_(params) {}

  // `supported`: the area covered by every layer within top_layers above and bottom_layers
  // below; the part of an island's inner area outside it is solid skin, the rest sparse infill.
  // Lines turn by 90° from one layer index to the next.
  std::vector<IslandToolpaths> generate(const std::vector<Island>& islands,
                                        const ClipperLib::Paths& supported,
                                        const profiles::LayerRule& rule, int layer_index) const;

  // Intersection of outlines (an empty list or any empty outline gives the empty area).
  static ClipperLib::Paths intersect_all(const std::vector<const ClipperLib::Paths*>& outlines);

  // Segments of parallel lines at `angle_rad`, `spacing_mm` apart on a grid fixed to the bed
  // origin (shifted by `phase_mm`), clipped to `region` (even-odd). Each as {start, end}.
  static std::vector<std::pair<Point2, Point2>> scan_lines(const ClipperLib::Paths& region,
                                                           double angle_rad, double spacing_mm,
                                                           double phase_mm);

 private:
  // The island's walls, outermost first, into `out`; returns every loop (for the gap fill).
  ClipperLib::Paths add_walls(const Island& island, const profiles::LayerRule& rule,
                              IslandToolpaths& out) const;
  void fill_gaps(const ClipperLib::Paths& gaps, const profiles::LayerRule& rule,
                 IslandToolpaths& out) const;

  ToolpathParams params_;
};

}  // namespace zipfab::geometry
