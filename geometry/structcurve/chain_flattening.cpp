#include "geometry/structcurve/chain_flattening.hpp"

#include <cmath>
#include <numbers>

#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve {

namespace {

double cross2(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// The third corner of a triangle with base a → b, sides |ac| = da, |bc| = db, on the left of
// a → b when `left`.
Point2 third_corner(Point2 a, Point2 b, double da, double db, bool left) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double d = std::hypot(dx, dy);
  double x = (da * da - db * db + d * d) / (2 * d);
  double h2 = da * da - x * x;
  const double h = h2 > 0 ? std::sqrt(h2) : 0;
  const double ux = dx / d, uy = dy / d;
  const double side = left ? 1 : -1;
  return {a.x + x * ux - side * h * uy, a.y + x * uy + side * h * ux};
}

}  // namespace

void FlatTooth::update_outline() {
  std::vector<ClipperLib::Paths> parts;
  for (const auto& slab : slabs) parts.push_back(poly::to_paths(slab));
  outline = poly::to_polygons(poly::unite_all(parts));
}

void FlatChain::frame(double u, Point2& origin, double& angle) const {
  const double p = template_->pitch();
  const int n = static_cast<int>(centres_.size());
  if (u <= 0 || n < 2) {
    angle = angles_.front();
    origin = {centres_.front().x + u * std::cos(angle), centres_.front().y + u * std::sin(angle)};
    return;
  }
  if (u >= (n - 1) * p) {
    angle = angles_.back();
    const double du = u - (n - 1) * p;
    origin = {centres_.back().x + du * std::cos(angle), centres_.back().y + du * std::sin(angle)};
    return;
  }
  const int k = std::min(n - 2, static_cast<int>(std::floor(u / p)));
  const double tau = (u - k * p) / p;
  const double a0 = angles_[k], a1 = angles_[k + 1];
  const double turn = a1 - a0;
  // Arc from f_k with the tangent turning at a constant rate; then a similarity so that it ends
  // exactly at f_(k+1).
  auto arc = [&](double t) -> Point2 {
    if (std::abs(turn) < 1e-12) return {p * t * std::cos(a0), p * t * std::sin(a0)};
    const double k_rate = turn / p;
    return {(std::sin(a0 + k_rate * p * t) - std::sin(a0)) / k_rate,
            (std::cos(a0) - std::cos(a0 + k_rate * p * t)) / k_rate};
  };
  const Point2 end = arc(1);
  const Point2 want{centres_[k + 1].x - centres_[k].x, centres_[k + 1].y - centres_[k].y};
  const double e2 = end.x * end.x + end.y * end.y;
  const double sr = (want.x * end.x + want.y * end.y) / e2,
               si = (want.y * end.x - want.x * end.y) / e2;
  const Point2 a = arc(tau);
  origin = {centres_[k].x + sr * a.x - si * a.y, centres_[k].y + si * a.x + sr * a.y};
  angle = a0 + tau * turn;
}

Point2 FlatChain::map(Point2 q) const {
  Point2 origin;
  double angle = 0;
  frame(q.x, origin, angle);
  return {origin.x - q.y * std::sin(angle), origin.y + q.y * std::cos(angle)};
}

Polygons2 FlatChain::mesh_area(int chain, int first_tooth, int last_tooth) const {
  const auto& t = *template_;
  const double u0 = first_tooth * t.pitch() + t.u_min();
  const double u1 = last_tooth * t.pitch() + t.u_max();
  const double sign = chain == 0 ? 1 : -1;
  const double v0 = sign * t.mesh_band_inner(), v1 = sign * t.mesh_band_outer();
  Polygon2 band;
  const int steps = std::max(2, static_cast<int>(std::ceil((u1 - u0) / 1.0)));
  for (int k = 0; k <= steps; ++k) band.push_back(map({u0 + (u1 - u0) * k / steps, v0}));
  for (int k = steps; k >= 0; --k) band.push_back(map({u0 + (u1 - u0) * k / steps, v1}));
  if (poly::area(Polygons2{band}) < 0) std::reverse(band.begin(), band.end());
  return {band};
}

FlatChain ChainFlattening::flatten(const ToothChain& chain) {
  FlatChain flat;
  const ToothTemplate& t = chain.tooth_template();
  flat.template_ = &t;
  const auto& teeth = chain.teeth();
  const int n = static_cast<int>(teeth.size());

  // The pivot triangle strip, laid flat from the template's own first two pivots.
  std::vector<Point2> q(n);
  q[0] = t.pivot(0);
  {
    const Point2 d{t.pivot(1).x - t.pivot(0).x, t.pivot(1).y - t.pivot(0).y};
    const double len = norm(teeth[1].pivot - teeth[0].pivot) / std::hypot(d.x, d.y);
    q[1] = {q[0].x + d.x * len, q[0].y + d.y * len};
  }
  for (int k = 0; k + 2 < n; ++k) {
    const bool left = cross2(t.pivot(k), t.pivot(k + 1), t.pivot(k + 2)) > 0;
    q[k + 2] = third_corner(q[k], q[k + 1], norm(teeth[k + 2].pivot - teeth[k].pivot),
                            norm(teeth[k + 2].pivot - teeth[k + 1].pivot), left);
  }

  // Tangent at pivot i: along the chord of the other line, e_(i-1) → e_(i+1).
  std::vector<double> angles(n);
  for (int i = 1; i + 1 < n; ++i)
    angles[i] = std::atan2(q[i + 1].y - q[i - 1].y, q[i + 1].x - q[i - 1].x);
  for (int i = 2; i + 1 < n; ++i) {  // continuous
    while (angles[i] - angles[i - 1] > std::numbers::pi) angles[i] -= 2 * std::numbers::pi;
    while (angles[i] - angles[i - 1] < -std::numbers::pi) angles[i] += 2 * std::numbers::pi;
  }
  angles[0] = n > 3 ? 2 * angles[1] - angles[2] : angles[1];
  angles[n - 1] = n > 3 ? 2 * angles[n - 2] - angles[n - 3] : angles[n - 2];
  flat.angles_ = angles;
  flat.centres_.resize(n);
  for (int i = 0; i < n; ++i) {
    const double v = t.pivot(i).y;
    flat.centres_[i] = {q[i].x + v * std::sin(angles[i]), q[i].y - v * std::cos(angles[i])};
  }

  for (int i = 0; i < n; ++i) {
    FlatTooth tooth;
    tooth.index = i;
    tooth.chain = ToothTemplate::chain_of(i);
    tooth.pivot = q[i];
    tooth.angle = angles[i];
    const Point2 base = t.pivot(i + 1);
    Point2 origin;
    double angle = 0;
    flat.frame(base.x, origin, angle);
    const Rigid2 peg_move = Rigid2::frame_to_frame({base.x, 0}, 0, origin, angle);
    for (std::size_t k = 0; k < t.slabs().size(); ++k) {
      const ToothShape shape = t.tooth(i, k);
      Polygons2 all =
          poly::mapped(poly::densified(shape.body, 0.5), [&](Point2 p) { return flat.map(p); });
      const Polygons2 peg = poly::transformed(shape.peg, peg_move);
      all.insert(all.end(), peg.begin(), peg.end());
      tooth.slabs.push_back(poly::to_polygons(poly::unite(poly::to_paths(all))));
    }
    tooth.update_outline();
    flat.teeth_.push_back(std::move(tooth));
  }
  return flat;
}

}  // namespace zipfab::geometry::structcurve
