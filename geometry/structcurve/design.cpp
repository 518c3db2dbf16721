#include "geometry/structcurve/design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/design_reader.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve {

const std::vector<std::string>& template_names() {
  static const std::vector<std::string> names = {"revolute-a", "revolute-b"};
  return names;
}

Design Design::parse(const DesignReader& reader) {
  const YAML::Node& root = reader.root();
  Design design;
  design.source = reader.source();
  auto spline = reader.required("spline");
  if (!spline.IsMap())
    reader.fail(spline, "spline", "expected a map with control_points and theta_deg");
  reader.reject_unknown(spline, "spline.", {"control_points", "theta_deg"});
  auto points = spline["control_points"];
  if (!points) reader.fail(spline, "spline.control_points", "missing (required)");
  if (!points.IsSequence())
    reader.fail(points, "spline.control_points", "expected a list of [x, y, z]");
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto point = points[k];
    const std::string key = fmt::format("spline.control_points[{}]", k);
    if (!point.IsSequence() || point.size() != 3)
      reader.fail(point, key, "expected [x, y, z] in mm");
    design.control_points.push_back(
        {reader.real(point[0], key), reader.real(point[1], key), reader.real(point[2], key)});
    design.point_lines.push_back(DesignReader::line_of(point));
  }
  auto theta = spline["theta_deg"];
  if (!theta)
    reader.fail(spline, "spline.theta_deg", "missing (required): one angle per control point");
  if (!theta.IsSequence())
    reader.fail(theta, "spline.theta_deg", "expected a list of angles in degrees");
  for (std::size_t k = 0; k < theta.size(); ++k)
    design.theta_deg.push_back(reader.real(theta[k], fmt::format("spline.theta_deg[{}]", k)));
  if (design.theta_deg.size() != design.control_points.size())
    reader.fail(theta, "spline.theta_deg",
                fmt::format("{} angles for {} control points (one per control point)",
                            design.theta_deg.size(), design.control_points.size()));

  if (auto node = root["template"]) {
    design.template_name = reader.text(node, "template");
    const auto& names = template_names();
    if (std::find(names.begin(), names.end(), design.template_name) == names.end())
      reader.fail(node, "template",
                  fmt::format("unknown template '{}' (known: revolute-a, revolute-b)",
                              design.template_name));
  }
  if (auto node = root["tooth"]) {
    if (!node.IsMap()) reader.fail(node, "tooth", "expected a map {pitch, width, height}");
    reader.reject_unknown(node, "tooth.", {"pitch", "width", "height"});
    auto positive = [&](const char* key) -> std::optional<double> {
      auto value_node = node[key];
      if (!value_node) return std::nullopt;
      const std::string full = std::string("tooth.") + key;
      const double value = reader.real(value_node, full);
      if (value <= 0) reader.fail(value_node, full, fmt::format("{} mm must be positive", value));
      return value;
    };
    design.tooth.pitch = positive("pitch");
    design.tooth.width = positive("width");
    design.tooth.height = positive("height");
  }
  if (auto node = root["tolerance"]) {
    design.tolerance = reader.real(node, "tolerance");
    if (design.tolerance < min_tolerance || design.tolerance > max_tolerance)
      reader.fail(node, "tolerance",
                  fmt::format("{} mm is out of range {} … {} mm (0.6–1.2 recommended)",
                              design.tolerance, min_tolerance, max_tolerance));
  }
  design.validate();
  return design;
}

std::string Design::point_location(std::size_t k) const {
  const int line = k < point_lines.size() ? point_lines[k] : 0;
  if (line > 0) return fmt::format("{}:{}: spline.control_points[{}]", source, line, k);
  return fmt::format("{}: spline.control_points[{}]", source, k);
}

void Design::validate() const {
  const std::size_t n = control_points.size();
  if (n < 4 || (n - 1) % 3 != 0)
    throw DesignError(
        fmt::format("{}: spline.control_points: {} points; a piecewise cubic Bézier spline has "
                    "3n+1 (4, 7, 10, …)",
                    source, n));
  if (theta_deg.size() != n)
    throw DesignError(fmt::format("{}: spline.theta_deg: {} angles for {} control points", source,
                                  theta_deg.size(), n));
  for (std::size_t k = 0; k < n; ++k) {
    if (!is_finite(control_points[k]))
      throw DesignError(fmt::format("{}: not a finite point", point_location(k)));
    if (!std::isfinite(theta_deg[k]))
      throw DesignError(fmt::format("{}: spline.theta_deg[{}]: not finite", source, k));
  }
  double chord = 0, extent = 0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double d = norm(control_points[k + 1] - control_points[k]);
    chord += d;
    extent = std::max(extent, norm(control_points[k] - control_points[0]));
  }
  if (chord < 1e-6)
    throw DesignError(fmt::format("{}: spline.control_points: the curve has zero length", source));
  const double eps = std::max(1e-6, 1e-9 * extent);
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (norm(control_points[k + 1] - control_points[k]) < eps)
      throw DesignError(
          fmt::format("{}: coincides with control point {}; consecutive control points must differ "
                      "(the tangent "
                      "is undefined there)",
                      point_location(k + 1), k));
  // Joins must be C1 (here: G1 within 0.5°), or teeth would meet at a corner.
  for (std::size_t k = 3; k + 1 < n; k += 3) {
    const Vec3 in = normalized(control_points[k] - control_points[k - 1]);
    const Vec3 out = normalized(control_points[k + 1] - control_points[k]);
    const double angle = std::acos(std::clamp(dot(in, out), -1.0, 1.0)) * 180 / std::numbers::pi;
    if (angle > 0.5)
      throw DesignError(fmt::format(
          "{}: the curve has a corner here (the tangents differ by {:.1f}°); a smooth join needs "
          "control points {}, {} and {} on one line, in this order",
          point_location(k), angle, k - 1, k, k + 1));
  }
  if (tolerance < min_tolerance || tolerance > max_tolerance || !std::isfinite(tolerance))
    throw DesignError(
        fmt::format("{}: tolerance: {} mm is out of range {} … {} mm (0.6–1.2 recommended)", source,
                    tolerance, min_tolerance, max_tolerance));
  const auto& names = template_names();
  if (std::find(names.begin(), names.end(), template_name) == names.end())
    throw DesignError(
        fmt::format("{}: template: unknown template '{}' (known: revolute-a, revolute-b)", source,
                    template_name));
  for (auto [value, key] : {std::pair{tooth.pitch, "pitch"}, std::pair{tooth.width, "width"},
                            std::pair{tooth.height, "height"}})
    if (value && (!std::isfinite(*value) || *value <= 0))
      throw DesignError(fmt::format("{}: tooth.{}: {} mm must be positive", source, key, *value));
}

bool Design::apply_set(const std::string& key, const std::string& value) {
  if (key == "tolerance") {
    tolerance = DesignReader::real_text(value, key);
  } else if (key == "template") {
    if (value.empty()) throw DesignError(fmt::format("--set {}: empty value", key));
    template_name = value;
  } else if (key == "tooth.pitch") {
    tooth.pitch = DesignReader::real_text(value, key);
  } else if (key == "tooth.width") {
    tooth.width = DesignReader::real_text(value, key);
  } else if (key == "tooth.height") {
    tooth.height = DesignReader::real_text(value, key);
  } else {
    return false;
  }
  return true;
}

}  // namespace zipfab::geometry::structcurve
