#include "geometry/bed_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace zipfab::geometry {

std::vector<Point2> BedFit::convex_hull(std::vector<Point2> p) {
  std::sort(p.begin(), p.end(),
            [](Point2 a, Point2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3) return p;
  std::vector<Point2> hull(2 * p.size());
  std::size_t k = 0;
  auto cross = [](Point2 o, Point2 a, Point2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

Fit BedFit::fit(const std::vector<Point2>& points, BedArea bed) {
  const auto hull = convex_hull(points);
  Fit best;
  double best_area = std::numeric_limits<double>::infinity();
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = hull[i], b = hull[(i + 1) % n];
    const double edge = std::atan2(b.y - a.y, b.x - a.x);
    for (double turn : {-edge, -edge + std::numbers::pi / 2}) {
      const double c = std::cos(turn), s = std::sin(turn);
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const auto& q : hull) {
        const double x = c * q.x - s * q.y, y = s * q.x + c * q.y;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
      const double w = x1 - x0, d = y1 - y0;
      if (w <= bed.width + 1e-9 && d <= bed.depth + 1e-9 && w * d < best_area) {
        best_area = w * d;
        best = {true, turn, w, d};
      }
    }
  }
  return best;
}

}  // namespace zipfab::geometry
