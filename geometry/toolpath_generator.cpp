#include "geometry/toolpath_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/mesh_slicer.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

using ClipperLib::Paths;
using profiles::Feature;

ToolpathParams ToolpathParams::from(const profiles::Settings& settings) {
  ToolpathParams p;
  p.line_width = settings.get(profiles::key::line_width);
  p.infill_density_percent = settings.get(profiles::key::infill_density);
  p.infill_angle_deg = settings.get(profiles::key::infill_angle_deg);
  p.infill_overlap_percent = settings.get(profiles::key::infill_overlap_percent);
  p.gap_fill = settings.get(profiles::key::gap_fill);
  return p;
}

namespace {

Paths offset(const Paths& in, double delta_units,
             ClipperLib::EndType end = ClipperLib::etClosedPolygon) {
  Paths out;
  if (in.empty()) return out;
  ClipperLib::ClipperOffset offsetter(2.0);  // miter limit 2 keeps right-angle corners square
  offsetter.AddPaths(in, ClipperLib::jtMiter, end);
  offsetter.Execute(out, delta_units);
  return out;
}

struct UnitBox {
  ClipperLib::cInt min_x = std::numeric_limits<ClipperLib::cInt>::max(), min_y = min_x;
  ClipperLib::cInt max_x = std::numeric_limits<ClipperLib::cInt>::min(), max_y = max_x;
  void add(const ClipperLib::Path& path) {
    for (const auto& p : path) {
      min_x = std::min(min_x, p.X), max_x = std::max(max_x, p.X);
      min_y = std::min(min_y, p.Y), max_y = std::max(max_y, p.Y);
    }
  }
  bool meets(const UnitBox& other) const {
    return max_x >= other.min_x && min_x <= other.max_x && max_y >= other.min_y &&
           min_y <= other.max_y;
  }
};

// The polygons of `paths` whose bounding box meets `near`'s: enough to clip `near` against,
// and on a plate of many small teeth far cheaper than the whole layer.
Paths paths_near(const Paths& paths, const Paths& near) {
  UnitBox box;
  for (const auto& path : near) box.add(path);
  Paths out;
  for (const auto& path : paths) {
    UnitBox path_box;
    path_box.add(path);
    if (path_box.meets(box)) out.push_back(path);
  }
  return out;
}

Paths boolean(const Paths& a, const Paths& b, ClipperLib::ClipType type) {
  Paths out;
  if (a.empty()) return out;
  if (b.empty()) {
    if (type == ClipperLib::ctIntersection) return out;
    return a;  // a - {} = a ∪ {} = a
  }
  ClipperLib::Clipper clipper;
  clipper.AddPaths(a, ClipperLib::ptSubject, true);
  clipper.AddPaths(b, ClipperLib::ptClip, true);
  clipper.Execute(type, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

// Removes parts narrower than 2 r (slivers left between abutting regions by rounding).
Paths opening(const Paths& in, double r_units) {
  return offset(offset(in, -r_units), r_units);
}

double length_of(const Point2& a, const Point2& b) {
  return std::hypot(b.x - a.x, b.y - a.y);
}

double perimeter_mm(const ClipperLib::Path& path) {
  double length = 0;
  for (std::size_t i = 0; i < path.size(); ++i)
    length += length_of(to_point(path[i]), to_point(path[(i + 1) % path.size()]));
  return length;
}

ExtrusionPath line_path(Feature feature, const std::pair<Point2, Point2>& line, double width,
                        double flow) {
  ExtrusionPath path;
  path.feature = feature;
  path.points = {line.first, line.second};
  path.closed = false;
  path.width = width;
  path.flow = flow;
  return path;
}

// Direction of the larger spread of a region (radians), from its second moments of area.
double principal_angle(const Paths& region) {
  if (region.empty() || region.front().empty()) return 0;
  const double ox = to_mm(region.front().front().X), oy = to_mm(region.front().front().Y);
  double a = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (const auto& path : region) {
    for (std::size_t i = 0; i < path.size(); ++i) {
      const auto& p = path[i];
      const auto& q = path[(i + 1) % path.size()];
      const double xi = to_mm(p.X) - ox, yi = to_mm(p.Y) - oy;
      const double xj = to_mm(q.X) - ox, yj = to_mm(q.Y) - oy;
      const double c = xi * yj - xj * yi;
      a += c / 2;
      sx += (xi + xj) * c / 6;
      sy += (yi + yj) * c / 6;
      sxx += (xi * xi + xi * xj + xj * xj) * c / 12;
      syy += (yi * yi + yi * yj + yj * yj) * c / 12;
      sxy += (xi * yj + 2 * xi * yi + 2 * xj * yj + xj * yi) * c / 24;
    }
  }
  if (std::abs(a) < 1e-12) return 0;
  const double cx = sx / a, cy = sy / a;
  const double mu20 = sxx / a - cx * cx, mu02 = syy / a - cy * cy, mu11 = sxy / a - cx * cy;
  return 0.5 * std::atan2(2 * mu11, mu20 - mu02);
}

}  // namespace

Paths ToolpathGenerator::intersect_all(const std::vector<const Paths*>& outlines) {
  if (outlines.empty()) return {};
  for (const auto* outline : outlines)
    if (outline == nullptr || outline->empty()) return {};
  Paths result = *outlines.front();
  for (std::size_t i = 1; i < outlines.size() && !result.empty(); ++i)
    result = boolean(result, *outlines[i], ClipperLib::ctIntersection);
  return result;
}

std::vector<std::pair<Point2, Point2>> ToolpathGenerator::scan_lines(const Paths& region,
                                                                     double angle_rad,
                                                                     double spacing_mm,
                                                                     double phase_mm) {
  std::vector<std::pair<Point2, Point2>> lines;
  if (region.empty() || spacing_mm <= 0) return lines;
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  struct Crossing {
    long long line;
    double x;
  };
  std::vector<Crossing> crossings;
  for (const auto& path : region) {
    const std::size_t n = path.size();
    if (n < 3) continue;
    // In the frame turned by -angle the lines are horizontal: y' = phase + k * spacing.
    auto rotated = [&](const ClipperLib::IntPoint& p) {
      const double x = to_mm(p.X), y = to_mm(p.Y);
      return Point2{x * c + y * s, -x * s + y * c};
    };
    Point2 prev = rotated(path[n - 1]);
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 cur = rotated(path[i]);
      const double y0 = std::min(prev.y, cur.y), y1 = std::max(prev.y, cur.y);
      if (y1 > y0) {
        // Half-open [y0, y1): a vertex on a line is counted by exactly one of its edges.
        const auto k0 = static_cast<long long>(std::ceil((y0 - phase_mm) / spacing_mm));
        const auto k1 = static_cast<long long>(std::ceil((y1 - phase_mm) / spacing_mm));
        for (long long k = k0; k < k1; ++k) {
          const double y = phase_mm + static_cast<double>(k) * spacing_mm;
          const double x = prev.x + (y - prev.y) * (cur.x - prev.x) / (cur.y - prev.y);
          crossings.push_back({k, x});
        }
      }
      prev = cur;
    }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& a, const Crossing& b) {
    return a.line != b.line ? a.line < b.line : a.x < b.x;
  });
  auto back = [&](double x, double y) { return Point2{x * c - y * s, x * s + y * c}; };
  for (std::size_t i = 0; i + 1 < crossings.size();) {
    if (crossings[i].line != crossings[i + 1].line) {  // odd count: a degenerate touch
      ++i;
      continue;
    }
    const double y = phase_mm + static_cast<double>(crossings[i].line) * spacing_mm;
    if (crossings[i + 1].x > crossings[i].x)
      lines.emplace_back(back(crossings[i].x, y), back(crossings[i + 1].x, y));
    i += 2;
  }
  return lines;
}

void ToolpathGenerator::fill_gaps(const Paths& gaps, const profiles::LayerRule& rule,
                                  IslandToolpaths& out) const {
  const double lw = params_.line_width;
  const double flow = rule.flow_of(Feature::skin);
  for (const Island& gap : islands_of(gaps)) {
    double area = 0, perimeter = 0;
    for (const auto& path : gap) {
      area += ClipperLib::Area(path) / (units_per_mm * units_per_mm);
      perimeter += perimeter_mm(path);
    }
    if (area <= 0 || perimeter <= 0) continue;
    // Width of a strip with this area and perimeter (exact for a rectangle or a ring sector:
    // A = L w, P = 2 L + 2 w).
    const double discriminant = perimeter * perimeter / 4 - 4 * area;
    const double width =
        discriminant >= 0 ? (perimeter / 2 - std::sqrt(discriminant)) / 2 : 2 * area / perimeter;
    if (width <= lw) {
      // A thin strip, straight or curved (an arc tooth): one loop a quarter of its width in
      // from its edges, as wide as half the strip, so both sides together cover it.
      const Paths loops = offset(gap, -width / 4 * units_per_mm);
      double loop_length = 0;
      for (const auto& loop : loops) loop_length += perimeter_mm(loop);
      if (loop_length > 0) {
        const double loop_width = area / loop_length;  // the extruded area matches the gap's
        for (const auto& loop : loops) {
          ExtrusionPath path;
          path.feature = Feature::skin;
          path.closed = true;
          path.width = loop_width;
          path.flow = flow;
          for (const auto& p : loop) path.points.push_back(to_point(p));
          out.gap_fill.push_back(std::move(path));
        }
        continue;
      }
    }
    // A wider gap: lines along its long direction, as many as its extent across needs, each
    // as wide as its share of that extent.
    const double angle = principal_angle(gap);
    const double c = std::cos(angle), s = std::sin(angle);
    double y_min = 1e300, y_max = -1e300;
    for (const auto& p : gap.front()) {
      const double y = -to_mm(p.X) * s + to_mm(p.Y) * c;
      y_min = std::min(y_min, y);
      y_max = std::max(y_max, y);
    }
    const double extent = y_max - y_min;
    if (extent <= 0) continue;
    const int count = std::max(1, static_cast<int>(std::ceil(extent / lw - 0.05)));
    const double spacing = extent / count;
    for (const auto& line : scan_lines(gap, angle, spacing, y_min + spacing / 2)) {
      if (length_of(line.first, line.second) < 0.1 * lw) continue;
      out.gap_fill.push_back(line_path(Feature::skin, line, spacing, flow));
    }
  }
}

ClipperLib::Paths ToolpathGenerator::add_walls(const Island& island,
                                               const profiles::LayerRule& rule,
                                               IslandToolpaths& out) const {
  const double lw_mm = params_.line_width;
  const double lw = lw_mm * units_per_mm;
  const double min_loop_area = 0.01 * lw * lw;
  const double min_loop_width = 0.6 * lw;
  Paths all_loops;
  for (int k = 0; k < std::max(0, rule.wall_count); ++k) {
    // A loop narrower than min_loop_width would mostly overlap itself; gap fill does better.
    Paths loops = opening(offset(island, -(0.5 + k) * lw), min_loop_width / 2);
    loops.erase(std::remove_if(loops.begin(), loops.end(),
                               [&](const auto& loop) {
                                 return std::abs(ClipperLib::Area(loop)) < min_loop_area;
                               }),
                loops.end());
    if (loops.empty()) break;  // the inner walls no longer fit; gap fill takes over
    std::vector<ExtrusionPath> level;
    const Feature feature = k == 0 ? Feature::outer_wall : Feature::inner_wall;
    for (const auto& loop : loops) {
      ExtrusionPath path;
      path.feature = feature;
      path.closed = true;
      path.width = lw_mm;
      path.flow = rule.flow_of(feature);
      path.points.reserve(loop.size());
      for (const auto& p : loop) path.points.push_back(to_point(p));
      level.push_back(std::move(path));
    }
    out.walls.push_back(std::move(level));
    all_loops.insert(all_loops.end(), loops.begin(), loops.end());
  }
  return all_loops;
}

std::vector<IslandToolpaths> ToolpathGenerator::generate(const std::vector<Island>& islands,
                                                         const Paths& supported,
                                                         const profiles::LayerRule& rule,
                                                         int layer_index) const {
  std::vector<IslandToolpaths> result;
  if (!rule.extrude) return result;
  const double lw_mm = params_.line_width;
  const double lw = lw_mm * units_per_mm;
  const double angle =
      (params_.infill_angle_deg + 90.0 * (layer_index % 2)) * std::numbers::pi / 180.0;
  const int wall_count = std::max(0, rule.wall_count);
  // A skin or infill line shorter than half its width is a dot in a corner the walls' overlap
  // covers; it costs a travel and a line on the link for almost no plastic.
  const double min_line_mm = 0.5 * lw_mm;

  for (const Island& island : islands) {
    IslandToolpaths out;
    out.outline = island;
    const Paths all_loops = add_walls(island, rule, out);

    // Inside the walls; skin and infill lines reach into the innermost wall by the overlap.
    const Paths inner = wall_count > 0 ? offset(island, -wall_count * lw) : island;
    const Paths fill_clip =
        wall_count > 0 ? offset(inner, params_.infill_overlap_percent / 100.0 * lw) : inner;
    Paths skin_area, infill_area;
    if (rule.skin) {
      const Paths local_supported = paths_near(supported, fill_clip);
      skin_area = boolean(fill_clip, local_supported, ClipperLib::ctDifference);
      if (rule.infill)
        infill_area = boolean(fill_clip, local_supported, ClipperLib::ctIntersection);
    } else if (rule.infill) {
      infill_area = fill_clip;  // no solid skin: the whole inside is sparse
    }
    for (const auto& line : scan_lines(skin_area, angle, lw_mm, lw_mm / 2)) {
      if (length_of(line.first, line.second) < min_line_mm) continue;
      out.skin.push_back(line_path(Feature::skin, line, lw_mm, rule.flow_of(Feature::skin)));
    }
    if (params_.infill_density_percent > 0 && !infill_area.empty()) {
      const double spacing = lw_mm * 100.0 / params_.infill_density_percent;
      for (const auto& line : scan_lines(infill_area, angle, spacing, spacing / 2)) {
        if (length_of(line.first, line.second) < min_line_mm) continue;
        out.infill.push_back(
            line_path(Feature::infill, line, lw_mm, rule.flow_of(Feature::infill)));
      }
    }

    if (params_.gap_fill && rule.skin) {
      // What neither a wall's extrusion nor the inner area covers: thin teeth and ribs.
      Paths covered = offset(all_loops, lw / 2, ClipperLib::etClosedLine);
      covered.insert(covered.end(), inner.begin(), inner.end());
      Paths gaps = opening(boolean(island, covered, ClipperLib::ctDifference), 0.1 * lw);
      if (!gaps.empty()) fill_gaps(gaps, rule, out);
    }
    if (!out.walls.empty() || !out.skin.empty() || !out.infill.empty() || !out.gap_fill.empty())
      result.push_back(std::move(out));
  }
  return result;
}

}  // namespace zipfab::geometry
