#include "geometry/polygon_ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace zipfab::geometry {

using ClipperLib::Paths;

Rigid2 Rigid2::rotation_about(Point2 c, double angle) {
  Rigid2 r{std::cos(angle), std::sin(angle), 0, 0};
  const Point2 moved = r.apply(c);
  r.tx = c.x - moved.x;
  r.ty = c.y - moved.y;
  return r;
}

Rigid2 Rigid2::frame_to_frame(Point2 a, double alpha, Point2 b, double beta) {
  Rigid2 r{std::cos(beta - alpha), std::sin(beta - alpha), 0, 0};
  const Point2 moved = r.apply(a);
  r.tx = b.x - moved.x;
  r.ty = b.y - moved.y;
  return r;
}

Rigid2 Rigid2::then(const Rigid2& next) const {
  Rigid2 out;
  out.cos_a = next.cos_a * cos_a - next.sin_a * sin_a;
  out.sin_a = next.sin_a * cos_a + next.cos_a * sin_a;
  const Point2 t = next.apply({tx, ty});
  out.tx = t.x;
  out.ty = t.y;
  return out;
}

double Rigid2::angle() const {
  return std::atan2(sin_a, cos_a);
}

void Box2::add(Point2 p) {
  if (empty) {
    min_x = max_x = p.x;
    min_y = max_y = p.y;
    empty = false;
    return;
  }
  min_x = std::min(min_x, p.x);
  max_x = std::max(max_x, p.x);
  min_y = std::min(min_y, p.y);
  max_y = std::max(max_y, p.y);
}

void Box2::add(const Box2& other) {
  if (other.empty) return;
  add(Point2{other.min_x, other.min_y});
  add(Point2{other.max_x, other.max_y});
}

bool Box2::overlaps(const Box2& o, double margin) const {
  if (empty || o.empty) return false;
  return min_x <= o.max_x + margin && o.min_x <= max_x + margin && min_y <= o.max_y + margin &&
         o.min_y <= max_y + margin;
}

namespace poly {

Paths to_paths(const Polygons2& polygons) {
  Paths out;
  out.reserve(polygons.size());
  for (const auto& polygon : polygons) {
    ClipperLib::Path path;
    path.reserve(polygon.size());
    for (const auto& p : polygon) path.push_back({to_units(p.x), to_units(p.y)});
    out.push_back(std::move(path));
  }
  return out;
}

Polygons2 to_polygons(const Paths& paths) {
  Polygons2 out;
  out.reserve(paths.size());
  for (const auto& path : paths) {
    Polygon2 polygon;
    polygon.reserve(path.size());
    for (const auto& p : path) polygon.push_back(to_point(p));
    out.push_back(std::move(polygon));
  }
  return out;
}

namespace {

Paths boolean(ClipperLib::ClipType type, const Paths& a, const Paths& b) {
  ClipperLib::Clipper clipper;
  clipper.AddPaths(a, ClipperLib::ptSubject, true);
  if (!b.empty()) clipper.AddPaths(b, ClipperLib::ptClip, true);
  Paths out;
  clipper.Execute(type, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

}  // namespace

Paths unite(const Paths& a, const Paths& b) {
  return boolean(ClipperLib::ctUnion, a, b);
}

Paths unite_all(const std::vector<Paths>& parts) {
  ClipperLib::Clipper clipper;
  for (const auto& part : parts) clipper.AddPaths(part, ClipperLib::ptSubject, true);
  Paths out;
  clipper.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

Paths subtract(const Paths& a, const Paths& b) {
  if (b.empty()) return unite(a);
  return boolean(ClipperLib::ctDifference, a, b);
}

Paths intersect(const Paths& a, const Paths& b) {
  if (a.empty() || b.empty()) return {};
  return boolean(ClipperLib::ctIntersection, a, b);
}

Paths offset(const Paths& paths, double mm) {
  ClipperLib::ClipperOffset offsetter(2.0, 0.002 * units_per_mm);
  offsetter.AddPaths(paths, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  Paths out;
  offsetter.Execute(out, mm * units_per_mm);
  return out;
}

namespace {

void rdp(const ClipperLib::Path& in, std::size_t first, std::size_t last, double tol2,
         std::vector<bool>& keep) {
  if (last <= first + 1) return;
  const double ax = static_cast<double>(in[first].X), ay = static_cast<double>(in[first].Y);
  const double bx = static_cast<double>(in[last].X), by = static_cast<double>(in[last].Y);
  const double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
  double worst = -1;
  std::size_t at = first;
  for (std::size_t i = first + 1; i < last; ++i) {
    const double px = static_cast<double>(in[i].X) - ax, py = static_cast<double>(in[i].Y) - ay;
    double d2;
    if (l2 <= 0) {
      d2 = px * px + py * py;
    } else {
      const double c = px * dy - py * dx;
      d2 = c * c / l2;
    }
    if (d2 > worst) {
      worst = d2;
      at = i;
    }
  }
  if (worst > tol2) {
    keep[at] = true;
    rdp(in, first, at, tol2, keep);
    rdp(in, at, last, tol2, keep);
  }
}

}  // namespace

Paths simplified(const Paths& paths, double tolerance) {
  const double tol = tolerance * units_per_mm;
  Paths out;
  for (const auto& path : paths) {
    const std::size_t n = path.size();
    if (n < 8) {
      out.push_back(path);
      continue;
    }
    // Split the closed contour at vertex 0 and the vertex farthest from it.
    std::size_t far = 0;
    double best = -1;
    for (std::size_t i = 1; i < n; ++i) {
      const double dx = static_cast<double>(path[i].X - path[0].X),
                   dy = static_cast<double>(path[i].Y - path[0].Y);
      if (dx * dx + dy * dy > best) {
        best = dx * dx + dy * dy;
        far = i;
      }
    }
    ClipperLib::Path closed = path;
    closed.push_back(path[0]);
    std::vector<bool> keep(n + 1, false);
    keep[0] = keep[far] = keep[n] = true;
    rdp(closed, 0, far, tol * tol, keep);
    rdp(closed, far, n, tol * tol, keep);
    ClipperLib::Path reduced;
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i]) reduced.push_back(path[i]);
    if (reduced.size() >= 3) out.push_back(std::move(reduced));
  }
  return unite(out);
}

double area(const Paths& paths) {
  double sum = 0;
  for (const auto& path : paths) sum += ClipperLib::Area(path);
  return sum / (units_per_mm * units_per_mm);
}

double area(const Polygons2& polygons) {
  double sum = 0;
  for (const auto& polygon : polygons) {
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point2& a = polygon[i];
      const Point2& b = polygon[(i + 1) % n];
      sum += a.x * b.y - b.x * a.y;
    }
  }
  return sum / 2;
}

Box2 bounds(const Polygons2& polygons) {
  Box2 box;
  for (const auto& polygon : polygons)
    for (const auto& p : polygon) box.add(p);
  return box;
}

Box2 bounds(const Paths& paths) {
  Box2 box;
  for (const auto& path : paths)
    for (const auto& p : path) box.add(to_point(p));
  return box;
}

Polygon2 circle(Point2 c, double radius, int segments) {
  Polygon2 out;
  out.reserve(segments);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * std::numbers::pi * i / segments;
    out.push_back({c.x + radius * std::cos(a), c.y + radius * std::sin(a)});
  }
  return out;
}

Polygon2 rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Polygons2 densified(const Polygons2& polygons, double max_edge) {
  Polygons2 out;
  for (const auto& polygon : polygons) {
    Polygon2 dense;
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 a = polygon[i], b = polygon[(i + 1) % n];
      const double length = std::hypot(b.x - a.x, b.y - a.y);
      const int pieces = std::max(1, static_cast<int>(std::ceil(length / max_edge)));
      for (int k = 0; k < pieces; ++k) {
        const double t = static_cast<double>(k) / pieces;
        dense.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
      }
    }
    out.push_back(std::move(dense));
  }
  return out;
}

Polygons2 transformed(const Polygons2& polygons, const Rigid2& transform) {
  Polygons2 out = polygons;
  for (auto& polygon : out)
    for (auto& p : polygon) p = transform.apply(p);
  return out;
}

Polygons2 mapped(const Polygons2& polygons, const std::function<Point2(Point2)>& map) {
  Polygons2 out = polygons;
  for (auto& polygon : out)
    for (auto& p : polygon) p = map(p);
  return out;
}

Polygons2 mirrored_v(const Polygons2& polygons, double shift_u) {
  Polygons2 out;
  for (const auto& polygon : polygons) {
    Polygon2 m;
    // Reflection reverses orientation; walk backwards to keep outer contours counter-clockwise.
    for (auto it = polygon.rbegin(); it != polygon.rend(); ++it)
      m.push_back({it->x + shift_u, -it->y});
    out.push_back(std::move(m));
  }
  return out;
}

Paths swept(const Polygons2& shape, Point2 centre, double from, double to, double step) {
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(to - from) / step)));
  std::vector<Paths> level;
  level.reserve(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const double angle = from + (to - from) * k / steps;
    level.push_back(to_paths(transformed(shape, Rigid2::rotation_about(centre, angle))));
  }
  // Merge neighbours pairwise: each union then only meets the envelope of its two halves,
  // where one union of every copy would meet every copy's edges at once.
  while (level.size() > 1) {
    std::vector<Paths> next;
    next.reserve((level.size() + 1) / 2);
    for (std::size_t i = 0; i + 1 < level.size(); i += 2)
      next.push_back(simplified(unite(level[i], level[i + 1]), 0.0005));
    if (level.size() % 2) next.push_back(std::move(level.back()));
    level = std::move(next);
  }
  return level.front();
}

double penetration_depth(const Paths& a, const Paths& b) {
  const Box2 ba = bounds(a), bb = bounds(b);
  if (!ba.overlaps(bb)) return 0;
  const Paths common = intersect(a, b);
  if (common.empty() || std::abs(area(common)) < 1e-9) return 0;
  const Box2 box = bounds(common);
  double lo = 0, hi = 0.5 * std::min(box.width(), box.height()) + 1e-6;
  // Bisect on the inward offset that still leaves something: the inscribed radius.
  for (int i = 0; i < 24 && hi - lo > 1e-3; ++i) {
    const double mid = 0.5 * (lo + hi);
    ClipperLib::ClipperOffset offsetter(2.0, 0.0005 * units_per_mm);
    offsetter.AddPaths(common, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
    Paths inner;
    offsetter.Execute(inner, -mid * units_per_mm);
    if (inner.empty())
      hi = mid;
    else
      lo = mid;
  }
  return 2 * lo;
}

bool penetrates(const Paths& a, const Paths& b, double depth) {
  if (!bounds(a).overlaps(bounds(b))) return false;
  const Paths common = intersect(a, b);
  if (common.empty()) return false;
  ClipperLib::ClipperOffset offsetter(2.0, 0.0005 * units_per_mm);
  offsetter.AddPaths(common, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  Paths inner;
  offsetter.Execute(inner, -0.5 * depth * units_per_mm);
  return !inner.empty();
}

double overlap_area(const Paths& a, const Paths& b) {
  if (!bounds(a).overlaps(bounds(b))) return 0;
  return std::abs(area(intersect(a, b)));
}

namespace {

double point_segment(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

double one_way(const Polygons2& from, const Polygons2& to, const Box2& reach) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& polygon : from)
    for (const auto& p : polygon) {
      if (p.x < reach.min_x || p.x > reach.max_x || p.y < reach.min_y || p.y > reach.max_y)
        continue;
      for (const auto& q : to) {
        const std::size_t n = q.size();
        for (std::size_t i = 0; i < n; ++i)
          best = std::min(best, point_segment(p, q[i], q[(i + 1) % n]));
      }
    }
  return best;
}

}  // namespace

bool point_inside(const Polygons2& polygons, Point2 p) {
  int winding = 0;
  for (const auto& polygon : polygons) {
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 a = polygon[i], b = polygon[(i + 1) % n];
      const double cross = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
      if (a.y <= p.y) {
        if (b.y > p.y && cross > 0) ++winding;
      } else if (b.y <= p.y && cross < 0) {
        --winding;
      }
    }
  }
  return winding != 0;
}

double distance(const Polygons2& a, const Polygons2& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  const Paths pa = to_paths(a), pb = to_paths(b);
  if (!intersect(pa, pb).empty() && std::abs(area(intersect(pa, pb))) > 1e-9) return 0;
  const Box2 ba = bounds(a), bb = bounds(b);
  // Only vertices within the current best of the other set can matter; start with a generous
  // reach and shrink it.
  Box2 reach_b = bb, reach_a = ba;
  const double gap = std::max(
      {bb.min_x - ba.max_x, ba.min_x - bb.max_x, bb.min_y - ba.max_y, ba.min_y - bb.max_y, 0.0});
  const double margin = gap + 5.0;
  reach_b.min_x -= margin, reach_b.min_y -= margin, reach_b.max_x += margin,
      reach_b.max_y += margin;
  reach_a.min_x -= margin, reach_a.min_y -= margin, reach_a.max_x += margin,
      reach_a.max_y += margin;
  return std::min(one_way(a, b, reach_b), one_way(b, a, reach_a));
}

}  // namespace poly
}  // namespace zipfab::geometry
