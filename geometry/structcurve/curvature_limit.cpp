#include "geometry/structcurve/curvature_limit.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace zipfab::geometry::structcurve {

using ClipperLib::Paths;

namespace {

// The arc of curvature k through the origin, tangent to +u, bending toward +v.
struct Arc {
  double k = 0;
  Point2 point(double u) const {
    if (std::abs(k) < 1e-12) return {u, 0};
    return {std::sin(k * u) / k, (1 - std::cos(k * u)) / k};
  }
  double angle(double u) const { return k * u; }
  Point2 map(Point2 q) const {
    const Point2 c = point(q.x);
    const double a = angle(q.x);
    return {c.x - q.y * std::sin(a), c.y + q.y * std::cos(a)};
  }
};

std::vector<Paths> bent_tooth(const ToothTemplate& t, int i, const Arc& arc) {
  std::vector<Paths> out;
  const Point2 base = t.pivot(i + 1);
  const Rigid2 peg_move =
      Rigid2::frame_to_frame({base.x, 0}, 0, arc.point(base.x), arc.angle(base.x));
  for (std::size_t k = 0; k < t.slabs().size(); ++k) {
    const ToothShape shape = t.tooth(i, k);
    Polygons2 all =
        poly::mapped(poly::densified(shape.body, 0.5), [&](Point2 q) { return arc.map(q); });
    const Polygons2 peg = poly::transformed(shape.peg, peg_move);
    all.insert(all.end(), peg.begin(), peg.end());
    out.push_back(poly::to_paths(all));
  }
  return out;
}

std::vector<std::vector<Paths>> bent_chain(const ToothTemplate& t, double curvature) {
  const Arc arc{curvature};
  std::vector<std::vector<Paths>> teeth;
  for (int i = -1; i <= 3; ++i) teeth.push_back(bent_tooth(t, i, arc));
  return teeth;
}

bool penetrates_deeper(const ToothTemplate& t, double curvature, double depth) {
  const auto teeth = bent_chain(t, curvature);
  for (std::size_t a = 0; a < teeth.size(); ++a)
    for (std::size_t b = a + 1; b < teeth.size() && b <= a + 2; ++b)
      for (std::size_t k = 0; k < t.slabs().size(); ++k)
        if (poly::penetrates(teeth[a][k], teeth[b][k], depth)) return true;
  return false;
}

}  // namespace

double CurvatureLimit::in_plane_penetration(const ToothTemplate& t, double curvature) {
  const auto teeth = bent_chain(t, curvature);
  double worst = 0;
  for (std::size_t a = 0; a < teeth.size(); ++a)
    for (std::size_t b = a + 1; b < teeth.size() && b <= a + 2; ++b)
      for (std::size_t k = 0; k < t.slabs().size(); ++k)
        worst = std::max(worst, poly::penetration_depth(teeth[a][k], teeth[b][k]));
  return worst;
}

CurvatureLimits CurvatureLimit::compute(const ToothTemplate& t) {
  CurvatureLimits limits;
  const double allowed = t.tolerance() / 2;
  // Beyond 1 / (width / 2) the map folds the outer edge of the chain onto itself.
  double lo = 0, hi = 0.95 / (t.params().width / 2);
  auto too_deep = [&](double k) {
    return penetrates_deeper(t, k, allowed) || penetrates_deeper(t, -k, allowed);
  };
  if (!too_deep(hi)) {
    lo = hi;
  } else {
    for (int i = 0; i < 12; ++i) {
      const double mid = 0.5 * (lo + hi);
      (too_deep(mid) ? hi : lo) = mid;
    }
  }
  limits.in_plane = lo;
  const double ph = t.pitch() * t.params().height;
  limits.out_of_plane = t.tolerance() / ph;
  limits.twist = 2 * t.tolerance() / ph;
  return limits;
}

}  // namespace zipfab::geometry::structcurve
