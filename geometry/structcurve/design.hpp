// Design: a StructCurve design file (version 1), parsed and validated; errors name the key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/design_error.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::profiles {
class ProfileLoader;
}

namespace zipfab::geometry::structcurve {

// Tooth size; unset values take the template's defaults.
struct ToothSize {
  std::optional<double> pitch;   // mm of arc length between consecutive teeth (alternate chains)
  std::optional<double> width;   // mm across both chains, in the zipper plane
  std::optional<double> height;  // mm along the pivot axes: the printed thickness
};

struct Design {
  std::string source;  // file the design came from, named in messages
  std::string name;
  std::vector<Vec3> control_points;  // piecewise cubic Bézier, 3n+1 points
  std::vector<double> theta_deg;     // one per control point
  std::string template_name = "revolute-a";
  ToothSize tooth;
  double tolerance = 0.8;
  std::string printer;
  std::string material;
  std::string mesh;
  std::vector<std::string> overrides;  // setting overrides "key=value": `set:` then --set
  std::vector<int> point_lines;        // 1-based line of each control point (0 if unknown)

  static constexpr double min_tolerance = 0.3;
  static constexpr double max_tolerance = 2.0;

  // Reads and validates a design file; DesignError names file:line: key.
  static Design load(const std::string& path);
  // Parses text; `source` names it in messages.
  static Design parse(const std::string& text, const std::string& source);

  // Applies one --set key=value: design keys (tolerance, template, tooth.pitch, tooth.width,
  // tooth.height, name, printer, material, mesh) change the design, others become setting
  // overrides. Re-validates.
  void apply_set(const std::string& assignment);

  // Checks the geometry and values (point count, coincident points, corners, zero length, θ
  // count, tolerance range, template name). Called by load/parse/apply_set.
  void validate() const;
  // Checks that the printer, material and mesh profiles exist.
  void validate_profiles(const profiles::ProfileLoader& loader) const;

  // "file:line: spline.control_points[k]" for messages about a control point.
  std::string point_location(std::size_t k) const;
};

// The shipped templates.
const std::vector<std::string>& template_names();

}  // namespace zipfab::geometry::structcurve
