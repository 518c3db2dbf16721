// Polygon operations for the design pipeline: Clipper booleans and offsets in mm, rigid
// transforms, penetration depth and distance between polygon sets.
#pragma once

#include <functional>
#include <vector>

#include "geometry/clipper_units.hpp"
#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

using Polygon2 = std::vector<Point2>;
using Polygons2 = std::vector<Polygon2>;

// A rotation by `angle` (radians, counter-clockwise) followed by a translation.
struct Rigid2 {
  double cos_a = 1, sin_a = 0, tx = 0, ty = 0;

  static Rigid2 rotation_about(Point2 centre, double angle);
  static Rigid2 translation(double dx, double dy) { return {1, 0, dx, dy}; }
  // The transform that takes frame (origin a, direction angle alpha) to (origin b, angle beta).
  static Rigid2 frame_to_frame(Point2 a, double alpha, Point2 b, double beta);

  Point2 apply(Point2 p) const {
    return {cos_a * p.x - sin_a * p.y + tx, sin_a * p.x + cos_a * p.y + ty};
  }
  Rigid2 then(const Rigid2& next) const;  // first this, then next
  double angle() const;
};

struct Box2 {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  bool empty = true;
  void add(Point2 p);
  void add(const Box2& other);
  bool overlaps(const Box2& other, double margin = 0) const;
  double width() const { return empty ? 0 : max_x - min_x; }
  double height() const { return empty ? 0 : max_y - min_y; }
};

namespace poly {

ClipperLib::Paths to_paths(const Polygons2& polygons);
Polygons2 to_polygons(const ClipperLib::Paths& paths);

ClipperLib::Paths unite(const ClipperLib::Paths& a, const ClipperLib::Paths& b = {});
ClipperLib::Paths unite_all(const std::vector<ClipperLib::Paths>& parts);
ClipperLib::Paths subtract(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
ClipperLib::Paths intersect(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
// Round-joined offset by `mm` (negative shrinks); arcs within 0.002 mm of true circles.
ClipperLib::Paths offset(const ClipperLib::Paths& paths, double mm);

// Drops vertices that are within `tolerance` mm of the line through their kept neighbours
// (Ramer–Douglas–Peucker per contour), then repairs any self-touching with a union. Swept
// unions have thousands of needless vertices. (Clipper's CleanPolygons is not used: on such
// dense contours it removes whole features.)
ClipperLib::Paths simplified(const ClipperLib::Paths& paths, double tolerance);

double area(const ClipperLib::Paths& paths);  // mm², holes negative
double area(const Polygons2& polygons);
Box2 bounds(const Polygons2& polygons);
Box2 bounds(const ClipperLib::Paths& paths);

Polygon2 circle(Point2 centre, double radius, int segments = 96);
Polygon2 rectangle(double x0, double y0, double x1, double y1);
// Splits edges longer than max_edge so a non-rigid map bends them.
Polygons2 densified(const Polygons2& polygons, double max_edge);
Polygons2 transformed(const Polygons2& polygons, const Rigid2& transform);
Polygons2 mapped(const Polygons2& polygons, const std::function<Point2(Point2)>& map);
Polygons2 mirrored_v(const Polygons2& polygons, double shift_u);  // (u, v) -> (u + shift, -v)

// The union of `shape` turned about `centre` through every angle between from and to
// (radians), sampled every `step`: what a neighbour sweeps through while it swings.
ClipperLib::Paths swept(const Polygons2& shape, Point2 centre, double from, double to, double step);

// How deep two polygon sets overlap: the diameter of the largest circle inside their
// intersection (0 when they do not overlap), to about 1 µm.
double penetration_depth(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
// Whether the overlap of a and b is at least `depth` deep (holds a circle of that diameter):
// one offset instead of penetration_depth's bisection.
bool penetrates(const ClipperLib::Paths& a, const ClipperLib::Paths& b, double depth);
// Area of the overlap, mm².
double overlap_area(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
// Smallest distance between the outlines of two polygon sets; 0 when they overlap.
double distance(const Polygons2& a, const Polygons2& b);
bool point_inside(const Polygons2& polygons, Point2 p);  // non-zero rule

}  // namespace poly
}  // namespace zipfab::geometry
