#include "geometry/arc_fitter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace zipfab::geometry {

namespace {

constexpr double two_pi = 2 * std::numbers::pi;
// A full turn is left to straight segments: a firmware takes an arc whose end is its start for
// a whole circle.
constexpr double max_sweep = two_pi - 0.1;

double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

double round_to(double value, double grid) {
  return std::round(value / grid) * grid;
}

}  // namespace

double ArcFitter::firmware_sagitta_mm(double radius, double sweep) const {
  const double travel = radius * sweep;
  const double by_length = std::round(travel / options_.firmware_segment_mm);
  const double by_circle = std::ceil(options_.firmware_circle_segments * sweep / two_pi);
  const double segments = std::max({by_length, by_circle, 1.0});
  return radius * (1 - std::cos(sweep / segments / 2));
}

bool ArcFitter::fits(std::span<const Point2> points, std::size_t first, std::size_t last,
                     Circle& circle) const {
  const Point2 a = points[first], b = points[(first + last) / 2], c = points[last];
  const double d = 2 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
  if (std::fabs(d) < 1e-12) return false;
  const double a2 = a.x * a.x + a.y * a.y, b2 = b.x * b.x + b.y * b.y, c2 = c.x * c.x + c.y * c.y;
  const double cx =
      round_to((a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d, options_.grid_mm);
  const double cy =
      round_to((a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d, options_.grid_mm);
  // The firmware takes the radius from the start and the centre.
  const double radius = std::hypot(a.x - cx, a.y - cy);
  if (radius < options_.min_radius_mm || radius > options_.max_radius_mm) return false;
  const bool clockwise = cross(b.x - a.x, b.y - a.y, c.x - b.x, c.y - b.y) < 0;
  const double direction = clockwise ? -1 : 1;
  double sweep = 0;
  for (std::size_t k = first; k < last; ++k) {
    const double ux = points[k].x - cx, uy = points[k].y - cy;
    const double vx = points[k + 1].x - cx, vy = points[k + 1].y - cy;
    const double step = std::atan2(cross(ux, uy, vx, vy), ux * vx + uy * vy) * direction;
    // Every segment turns the same way round the centre, by less than a quarter turn.
    if (step <= 0 || step > std::numbers::pi / 2) return false;
    sweep += step;
  }
  if (sweep > max_sweep) return false;
  // Radially, the firmware's chords lie between R - sagitta and R, the segments' vertices
  // anywhere within the deviation: a vertex outside the circle is farther from the chords by
  // the sagitta, one inside is not (both cut inwards).
  const double deviation = options_.deviation_mm;
  const double outward = deviation - firmware_sagitta_mm(radius, sweep);
  if (outward <= 0) return false;
  for (std::size_t k = first; k <= last; ++k) {
    const double off = std::hypot(points[k].x - cx, points[k].y - cy) - radius;
    if (off > outward || -off > deviation) return false;
  }
  // The point of each segment nearest the centre is where it cuts deepest inside the arc.
  for (std::size_t k = first; k < last; ++k) {
    const Point2 p = points[k], q = points[k + 1];
    const double sx = q.x - p.x, sy = q.y - p.y;
    const double length2 = sx * sx + sy * sy;
    const double t = std::clamp(((cx - p.x) * sx + (cy - p.y) * sy) / length2, 0.0, 1.0);
    const double nearest = std::hypot(p.x + t * sx - cx, p.y + t * sy - cy);
    if (radius - nearest > deviation) return false;
  }
  circle = Circle{{cx, cy}, radius, clockwise, sweep};
  return true;
}

std::vector<FittedMove> ArcFitter::fit(std::span<const Point2> points) const {
  std::vector<FittedMove> moves;
  const std::size_t n = points.size();
  const std::size_t min_segments = std::max<std::size_t>(options_.min_segments, 2);
  std::size_t i = 0;
  while (i + 1 < n) {
    std::size_t best = 0;
    Circle found, circle;
    // Greedy, as ArcWelder: the longest run from i that still fits.
    for (std::size_t j = i + min_segments; j < n && fits(points, i, j, circle); ++j) {
      best = j;
      found = circle;
    }
    if (best > 0) {
      moves.push_back(
          {points[best], true, found.centre, found.clockwise, found.radius * found.sweep});
      i = best;
      continue;
    }
    const Point2 p = points[i], q = points[i + 1];
    moves.push_back({q, false, {}, false, std::hypot(q.x - p.x, q.y - p.y)});
    ++i;
  }
  return moves;
}

}  // namespace zipfab::geometry
