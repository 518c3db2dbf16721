#include "geometry/path_simplifier.hpp"

#include <algorithm>
#include <cmath>

namespace zipfab::geometry {

namespace {

// A run is cut after this many points so that the check of every skipped point (quadratic in
// the run) stays cheap on a long straight edge cut into tiny pieces.
constexpr std::size_t max_run = 256;

// A chord of a convex curve cuts inside it: on a 3 mm screw every wall would lose 1 % of its
// length and every layer 2 % of its area at the full deviation. So each chord is moved out by
// the mean offset of the points it replaces, which keeps their area (see open()).

// Kept vertices where the path turns by more than this stay where they are (a corner is exact).
constexpr double min_cos_to_move = 0.5;  // 60°

double distance(const Point2& a, const Point2& b) {
  return std::hypot(b.x - a.x, b.y - a.y);
}

// Distance from p to the segment a–b.
double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  if (length2 <= 0) return distance(p, a);
  const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length2, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// How sharply the path turns at b (0 straight on, π straight back).
double turn_at(const Point2& a, const Point2& b, const Point2& c) {
  const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - b.x, vy = c.y - b.y;
  return std::abs(std::atan2(ux * vy - uy * vx, ux * vx + uy * vy));
}

// Unit normal to the left of a → b (zero for a point).
Point2 left_normal(const Point2& a, const Point2& b) {
  const double length = distance(a, b);
  if (length <= 0) return {0, 0};
  return {-(b.y - a.y) / length, (b.x - a.x) / length};
}

// The area between points[from..to] and their chord, over the chord's length: how far, on
// average, the replaced path lies to the chord's left.
double mean_offset(const std::vector<Point2>& points, std::size_t from, std::size_t to) {
  const Point2& a = points[from];
  const double length = distance(a, points[to]);
  if (length <= 0) return 0;
  const double ux = (points[to].x - a.x) / length, uy = (points[to].y - a.y) / length;
  double area = 0, t0 = 0, o0 = 0;
  for (std::size_t k = from + 1; k <= to; ++k) {
    const double dx = points[k].x - a.x, dy = points[k].y - a.y;
    const double t = dx * ux + dy * uy, o = -dx * uy + dy * ux;
    area += (t - t0) * (o + o0) / 2;
    t0 = t, o0 = o;
  }
  return area / length;
}

}  // namespace

bool PathSimplifier::removable(const std::vector<Point2>& points, std::size_t k) const {
  const Point2 &before = points[k - 1], &at = points[k], &after = points[k + 1];
  if (std::min(distance(before, at), distance(at, after)) < resolution_mm_) return true;
  // Long segments on both sides: the vertex goes only if it is on their line (a split edge).
  return distance_to_segment(at, before, after) <= deviation_mm_ * 1e-2;
}

std::vector<PathSimplifier::Run> PathSimplifier::runs(const std::vector<Point2>& points) const {
  const std::size_t n = points.size();
  std::vector<Run> out;
  std::size_t anchor = 0;
  while (anchor + 1 < n) {
    std::size_t end = anchor + 1;
    for (std::size_t j = anchor + 2; j < n && j - anchor <= max_run; ++j) {
      if (!removable(points, j - 1)) break;
      // Every point skipped lies within the deviation of the chord; the capsule around the
      // chord is convex, so the original segments between them do too, and the chord is
      // within the deviation of the original path since that path runs its whole length.
      bool within = true;
      for (std::size_t k = anchor + 1; k < j && within; ++k)
        within = distance_to_segment(points[k], points[anchor], points[j]) <= deviation_mm_;
      if (!within) break;
      end = j;
    }
    out.push_back({end, mean_offset(points, anchor, end)});
    anchor = end;
  }
  return out;
}

std::vector<Point2> PathSimplifier::open(const std::vector<Point2>& points) const {
  if (!enabled() || points.size() < 3) return points;
  const std::vector<Run> chords = runs(points);
  std::vector<Point2> out;
  out.reserve(chords.size() + 1);
  out.push_back(points.front());
  for (std::size_t i = 0; i < chords.size(); ++i) {
    const Point2& at = points[chords[i].end];
    if (i + 1 == chords.size()) {
      out.push_back(at);  // the last point stays
      break;
    }
    // Where the two chords, each moved by its mean offset, meet: the vertex moves along the
    // sum of their normals by the mean of their offsets over 1 + cos(turn).
    const Point2& before = points[i == 0 ? 0 : chords[i - 1].end];
    const Point2& after = points[chords[i + 1].end];
    const Point2 n1 = left_normal(before, at), n2 = left_normal(at, after);
    const double cos_turn = n1.x * n2.x + n1.y * n2.y;
    const double offset = (chords[i].mean_offset_mm + chords[i + 1].mean_offset_mm) / 2;
    if (cos_turn < min_cos_to_move) {
      out.push_back(at);
      continue;
    }
    const double scale = offset / (1 + cos_turn);
    out.push_back({at.x + (n1.x + n2.x) * scale, at.y + (n1.y + n2.y) * scale});
  }
  keep_within_deviation(points, chords, out);
  return out;
}

// A moved vertex is a guess from its two chords' offsets; where a chord's points (an S bend, a
// corner next to a curve) end up farther than the deviation from it, both of its vertices go
// back to their places, until every chord holds. Unmoved, every chord holds by construction.
void PathSimplifier::keep_within_deviation(const std::vector<Point2>& points,
                                           const std::vector<Run>& chords,
                                           std::vector<Point2>& out) const {
  const double slack = deviation_mm_ * (1 + 1e-9);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < chords.size(); ++i) {
      const std::size_t from = i == 0 ? 0 : chords[i - 1].end, to = chords[i].end;
      bool holds =
          distance(out[i], points[from]) <= slack && distance(out[i + 1], points[to]) <= slack;
      for (std::size_t k = from + 1; k < to && holds; ++k)
        holds = distance_to_segment(points[k], out[i], out[i + 1]) <= slack;
      if (holds) continue;
      if (distance(out[i], points[from]) > 0 || distance(out[i + 1], points[to]) > 0) {
        out[i] = points[from], out[i + 1] = points[to];
        changed = true;
      }
    }
  }
}

std::vector<Point2> PathSimplifier::closed(const std::vector<Point2>& points) const {
  const std::size_t n = points.size();
  if (!enabled() || n < 4) return points;
  // Start at the sharpest corner: it is kept in place, as an open path keeps its ends.
  std::size_t start = 0;
  double sharpest = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double turn = turn_at(points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
    if (turn > sharpest) sharpest = turn, start = i;
  }
  std::vector<Point2> ring;
  ring.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i) ring.push_back(points[(start + i) % n]);
  std::vector<Point2> out = open(ring);
  out.pop_back();                                        // the start again
  if (out.size() < 3 || out.size() == n) return points;  // nothing to gain, or nothing left
  return out;
}

ClipperLib::Path PathSimplifier::closed(const ClipperLib::Path& loop) const {
  if (!enabled() || loop.size() < 4) return loop;
  std::vector<Point2> points;
  points.reserve(loop.size());
  for (const auto& p : loop) points.push_back(to_point(p));
  const std::vector<Point2> simplified = closed(points);
  if (simplified.size() == loop.size()) return loop;
  ClipperLib::Path out;
  out.reserve(simplified.size());
  for (const auto& p : simplified) out.push_back({to_units(p.x), to_units(p.y)});
  return out;
}

void PathSimplifier::simplify(std::vector<Island>& islands) const {
  if (!enabled()) return;
  for (auto& island : islands)
    for (auto& loop : island) loop = closed(loop);
}

}  // namespace zipfab::geometry
