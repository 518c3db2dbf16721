#include "geometry/polygon_triangulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace zipfab::geometry {

namespace {

double cross(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool inside_triangle(Point2 p, Point2 a, Point2 b, Point2 c) {
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}

bool same(Point2 a, Point2 b) {
  return a.x == b.x && a.y == b.y;
}

bool segments_cross(Point2 a, Point2 b, Point2 c, Point2 d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// Splices each hole into `ring` (indices into `points`, which get the holes' vertices).
void bridge_holes(std::vector<Point2>& points, std::vector<std::uint32_t>& ring,
                  const std::vector<Polygon2>& holes) {
  // Bridge holes in, rightmost hole first, each from its rightmost vertex to the nearest outer
  // vertex the bridge can reach without crossing an edge.
  std::vector<std::size_t> order(holes.size());
  std::vector<std::uint32_t> hole_start(holes.size());
  for (std::size_t h = 0; h < holes.size(); ++h) {
    order[h] = h;
    hole_start[h] = static_cast<std::uint32_t>(points.size());
    points.insert(points.end(), holes[h].begin(), holes[h].end());
  }
  auto rightmost = [&](std::size_t h) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < holes[h].size(); ++k)
      if (holes[h][k].x > holes[h][best].x) best = k;
    return best;
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return holes[a][rightmost(a)].x > holes[b][rightmost(b)].x;
  });
  for (std::size_t h : order) {
    if (holes[h].size() < 3) continue;
    const std::size_t m = rightmost(h);
    const std::uint32_t mi = hole_start[h] + static_cast<std::uint32_t>(m);
    const Point2 mp = points[mi];
    std::size_t best = ring.size();
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Point2 q = points[ring[k]];
      const double d = std::hypot(q.x - mp.x, q.y - mp.y);
      if (d >= best_d) continue;
      bool blocked = false;
      for (std::size_t e = 0; e < ring.size() && !blocked; ++e)
        blocked = segments_cross(mp, q, points[ring[e]], points[ring[(e + 1) % ring.size()]]);
      for (std::size_t g = 0; g < holes.size() && !blocked; ++g)
        for (std::size_t e = 0; e < holes[g].size() && !blocked; ++e)
          blocked = segments_cross(mp, q, holes[g][e], holes[g][(e + 1) % holes[g].size()]);
      if (!blocked) {
        best = k;
        best_d = d;
      }
    }
    if (best == ring.size()) continue;  // no bridge: leave the hole out rather than fail
    std::vector<std::uint32_t> spliced(ring.begin(),
                                       ring.begin() + static_cast<std::ptrdiff_t>(best) + 1);
    const std::size_t n = holes[h].size();
    for (std::size_t k = 0; k <= n; ++k)
      spliced.push_back(hole_start[h] + static_cast<std::uint32_t>((m + k) % n));
    spliced.push_back(ring[best]);
    spliced.insert(spliced.end(), ring.begin() + static_cast<std::ptrdiff_t>(best) + 1, ring.end());
    ring = std::move(spliced);
  }
}

// Ear clipping of the bridged ring.
Triangles clip_ears(const std::vector<Point2>& points, const std::vector<std::uint32_t>& ring) {
  Triangles triangles;
  triangles.reserve(ring.size());
  std::vector<std::uint32_t> v = ring;
  std::size_t guard = 0;
  std::size_t i = 0;
  while (v.size() > 3 && guard < 4 * ring.size() * ring.size() + 16) {
    ++guard;
    const std::size_t n = v.size();
    const std::size_t ip = (i + n - 1) % n, in = (i + 1) % n;
    const Point2 a = points[v[ip]], b = points[v[i]], c = points[v[in]];
    bool ear = cross(a, b, c) > 0;
    for (std::size_t k = 0; k < n && ear; ++k) {
      if (k == ip || k == i || k == in) continue;
      const Point2 p = points[v[k]];
      if (same(p, a) || same(p, b) || same(p, c)) continue;
      if (inside_triangle(p, a, b, c)) ear = false;
    }
    if (ear || guard > 2 * ring.size() * ring.size()) {
      // Past the guard, clip anyway (degenerate input): a sliver beats an endless loop.
      if (std::abs(cross(a, b, c)) > 0) triangles.push_back({v[ip], v[i], v[in]});
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
      if (i >= v.size()) i = 0;
      continue;
    }
    i = (i + 1) % n;
  }
  if (v.size() == 3 && std::abs(cross(points[v[0]], points[v[1]], points[v[2]])) > 0)
    triangles.push_back({v[0], v[1], v[2]});
  return triangles;
}

}  // namespace

std::vector<std::array<std::uint32_t, 3>> PolygonTriangulator::triangulate(
    const Polygon2& outer, const std::vector<Polygon2>& holes) {
  std::vector<Point2> points(outer.begin(), outer.end());
  std::vector<std::uint32_t> ring(outer.size());
  for (std::uint32_t i = 0; i < ring.size(); ++i) ring[i] = i;
  bridge_holes(points, ring, holes);
  return clip_ears(points, ring);
}

}  // namespace zipfab::geometry
