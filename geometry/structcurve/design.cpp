#include "geometry/structcurve/design.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "geometry/vec3_ops.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::geometry::structcurve {

namespace {

std::string where(const std::string& source, const YAML::Node& node) {
  const auto mark = node.Mark();
  if (mark.line < 0) return source;
  return fmt::format("{}:{}", source, mark.line + 1);
}

[[noreturn]] void fail(const std::string& source, const YAML::Node& node, const std::string& key,
                       const std::string& what) {
  throw DesignError(fmt::format("{}: {}: {}", where(source, node), key, what));
}

double real_of(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(source, node, key, "expected a number");
  double value = 0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, node, key, fmt::format("'{}' is not a number", node.Scalar()));
  }
  if (!std::isfinite(value))
    fail(source, node, key, fmt::format("'{}' is not finite", node.Scalar()));
  return value;
}

std::string string_of(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar() || node.Scalar().empty())
    fail(source, node, key, "expected a non-empty text");
  return node.Scalar();
}

void reject_unknown(const std::string& source, const YAML::Node& map, const std::string& prefix,
                    const std::set<std::string>& known) {
  for (const auto& item : map) {
    const std::string key = item.first.Scalar();
    if (!known.contains(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(source, item.first, prefix + key, fmt::format("unknown key (known: {})", list));
    }
  }
}

double parse_real_text(const std::string& text, const std::string& key) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value))
    throw DesignError(fmt::format("--set {}: '{}' is not a finite number", key, text));
  return value;
}

}  // namespace

const std::vector<std::string>& template_names() {
  static const std::vector<std::string> names = {"revolute-a", "revolute-b"};
  return names;
}

Design Design::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DesignError(fmt::format("{}: cannot read the design file", path));
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

Design Design::parse(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw DesignError(
        fmt::format("{}:{}: not valid YAML: {}", source, error.mark.line + 1, error.msg));
  }
  if (!root.IsMap()) throw DesignError(fmt::format("{}: a design file is a YAML map", source));
  reject_unknown(source, root, "",
                 {"zipfab", "kind", "name", "spline", "template", "tooth", "tolerance", "printer",
                  "material", "mesh", "set"});
  auto required = [&](const char* key) {
    YAML::Node node = root[key];
    if (!node) throw DesignError(fmt::format("{}: {}: missing (required)", source, key));
    return node;
  };

  Design design;
  design.source = source;
  {
    auto node = required("zipfab");
    if (!node.IsScalar() || node.Scalar() != "1")
      fail(source, node, "zipfab",
           fmt::format("unsupported design file version '{}' (this zipfab reads 1)",
                       node.IsScalar() ? node.Scalar() : std::string("?")));
  }
  {
    auto node = required("kind");
    if (string_of(source, node, "kind") != "structcurve")
      fail(source, node, "kind",
           fmt::format("unknown kind '{}' (known: structcurve)", node.Scalar()));
  }
  design.name = string_of(source, required("name"), "name");
  for (char c : design.name)
    if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 32)
      fail(source, root["name"], "name", "must not contain '/', '\\' or control characters");

  auto spline = required("spline");
  if (!spline.IsMap())
    fail(source, spline, "spline", "expected a map with control_points and theta_deg");
  reject_unknown(source, spline, "spline.", {"control_points", "theta_deg"});
  auto points = spline["control_points"];
  if (!points) fail(source, spline, "spline.control_points", "missing (required)");
  if (!points.IsSequence())
    fail(source, points, "spline.control_points", "expected a list of [x, y, z]");
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto point = points[k];
    const std::string key = fmt::format("spline.control_points[{}]", k);
    if (!point.IsSequence() || point.size() != 3)
      fail(source, point, key, "expected [x, y, z] in mm");
    design.control_points.push_back({real_of(source, point[0], key), real_of(source, point[1], key),
                                     real_of(source, point[2], key)});
    design.point_lines.push_back(point.Mark().line >= 0 ? point.Mark().line + 1 : 0);
  }
  auto theta = spline["theta_deg"];
  if (!theta)
    fail(source, spline, "spline.theta_deg", "missing (required): one angle per control point");
  if (!theta.IsSequence())
    fail(source, theta, "spline.theta_deg", "expected a list of angles in degrees");
  for (std::size_t k = 0; k < theta.size(); ++k)
    design.theta_deg.push_back(real_of(source, theta[k], fmt::format("spline.theta_deg[{}]", k)));
  if (design.theta_deg.size() != design.control_points.size())
    fail(source, theta, "spline.theta_deg",
         fmt::format("{} angles for {} control points (one per control point)",
                     design.theta_deg.size(), design.control_points.size()));

  if (auto node = root["template"]) {
    design.template_name = string_of(source, node, "template");
    const auto& names = template_names();
    if (std::find(names.begin(), names.end(), design.template_name) == names.end())
      fail(source, node, "template",
           fmt::format("unknown template '{}' (known: revolute-a, revolute-b)",
                       design.template_name));
  }
  if (auto node = root["tooth"]) {
    if (!node.IsMap()) fail(source, node, "tooth", "expected a map {pitch, width, height}");
    reject_unknown(source, node, "tooth.", {"pitch", "width", "height"});
    auto positive = [&](const char* key) -> std::optional<double> {
      auto value_node = node[key];
      if (!value_node) return std::nullopt;
      const std::string full = std::string("tooth.") + key;
      const double value = real_of(source, value_node, full);
      if (value <= 0) fail(source, value_node, full, fmt::format("{} mm must be positive", value));
      return value;
    };
    design.tooth.pitch = positive("pitch");
    design.tooth.width = positive("width");
    design.tooth.height = positive("height");
  }
  if (auto node = root["tolerance"]) {
    design.tolerance = real_of(source, node, "tolerance");
    if (design.tolerance < min_tolerance || design.tolerance > max_tolerance)
      fail(source, node, "tolerance",
           fmt::format("{} mm is out of range {} … {} mm (0.6–1.2 recommended)", design.tolerance,
                       min_tolerance, max_tolerance));
  }
  design.printer = string_of(source, required("printer"), "printer");
  design.material = string_of(source, required("material"), "material");
  design.mesh = string_of(source, required("mesh"), "mesh");
  if (auto node = root["set"]) {
    if (!node.IsMap()) fail(source, node, "set", "expected a map of setting: value");
    for (const auto& item : node) {
      const std::string key = item.first.Scalar();
      if (!item.second.IsScalar() && !item.second.IsNull())
        fail(source, item.second, "set." + key, "expected a single value");
      design.overrides.push_back(key + "=" + (item.second.IsNull() ? "" : item.second.Scalar()));
    }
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

void Design::apply_set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw DesignError(fmt::format("--set '{}': expected key=value", assignment));
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  auto text = [&]() {
    if (value.empty()) throw DesignError(fmt::format("--set {}: empty value", key));
    return value;
  };
  if (key == "tolerance") {
    tolerance = parse_real_text(value, key);
  } else if (key == "template") {
    template_name = text();
  } else if (key == "tooth.pitch") {
    tooth.pitch = parse_real_text(value, key);
  } else if (key == "tooth.width") {
    tooth.width = parse_real_text(value, key);
  } else if (key == "tooth.height") {
    tooth.height = parse_real_text(value, key);
  } else if (key == "name") {
    name = text();
  } else if (key == "printer") {
    printer = text();
  } else if (key == "material") {
    material = text();
  } else if (key == "mesh") {
    mesh = text();
  } else {
    overrides.push_back(assignment);
    return;
  }
  try {
    validate();
  } catch (const DesignError& error) {
    throw DesignError(fmt::format("--set {}: {}", assignment, error.what()));
  }
}

void Design::validate_profiles(const profiles::ProfileLoader& loader) const {
  for (auto [kind, name_value] :
       {std::pair{"printer", printer}, std::pair{"material", material}, std::pair{"mesh", mesh}}) {
    try {
      loader.resolve(kind, name_value);
    } catch (const InputError& error) {
      throw DesignError(fmt::format("{}: {}: {}", source, kind, error.what()));
    }
  }
}

}  // namespace zipfab::geometry::structcurve
