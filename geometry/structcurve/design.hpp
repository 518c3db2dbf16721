// Design: the body of a StructCurve design file (its spline, template, tooth and tolerance),
// parsed and validated; errors name the file, line and key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/design_error.hpp"
#include "geometry/design_kind.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {
class DesignReader;
}

namespace zipfab::geometry::structcurve {

// Tooth size; unset values take the template's defaults.
struct ToothSize {
  std::optional<double> pitch;   // mm of arc length between consecutive teeth (alternate chains)
  std::optional<double> width;   // mm across both chains, in the zipper plane
  std::optional<double> height;  // mm along the pivot axes: the printed thickness
};

struct Design : DesignBody {
  std::string source;                // file the design came from, named in messages
  std::vector<Vec3> control_points;  // piecewise cubic Bézier, 3n+1 points
  std::vector<double> theta_deg;     // one per control point
  std::string template_name = "revolute-a";
  ToothSize tooth;
  double tolerance = 0.8;
  std::vector<int> point_lines;  // 1-based line of each control point (0 if unknown)

  static constexpr double min_tolerance = 0.3;
  static constexpr double max_tolerance = 2.0;

  // The body's keys (spline, template, tooth, tolerance) from a design file.
  static Design parse(const DesignReader& reader);

  // --set tolerance, template, tooth.pitch, tooth.width or tooth.height; false for other keys.
  bool apply_set(const std::string& key, const std::string& value) override;

  // Checks the geometry and values (point count, coincident points, corners, zero length, θ
  // count, tolerance range, template name, tooth sizes).
  void validate() const override;

  // "file:line: spline.control_points[k]" for messages about a control point.
  std::string point_location(std::size_t k) const;
};

// The shipped templates.
const std::vector<std::string>& template_names();

}  // namespace zipfab::geometry::structcurve
