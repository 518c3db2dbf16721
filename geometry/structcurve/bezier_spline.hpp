// BezierSpline: a piecewise cubic Bézier curve (3n+1 points) parametrised by arc length.
#pragma once

#include <cstddef>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::structcurve {

class BezierSpline {
 public:
  // A place on the curve: piece index and the piece's own parameter t in [0, 1].
  struct Location {
    std::size_t piece = 0;
    double t = 0;
  };

  // `points` has 3n+1 entries (validated by Design); piece j uses points 3j … 3j+3.
  explicit BezierSpline(std::vector<Vec3> points);

  std::size_t piece_count() const { return pieces_; }
  const std::vector<Vec3>& control_points() const { return points_; }
  double length() const { return piece_start_.back(); }

  // Evaluation by piece parameter.
  Vec3 eval(Location at) const;
  Vec3 first_derivative(Location at) const;   // d/dt
  Vec3 second_derivative(Location at) const;  // d²/dt²

  // Arc length from the start to a location (Gauss–Legendre per table interval).
  double arc_length_at(Location at) const;
  // The location at arc length s (clamped to [0, length]): table lookup, then Newton inside the
  // table interval's bracket, with bisection whenever Newton would leave it.
  Location locate(double s) const;

  Vec3 point(double s) const { return eval(locate(s)); }
  Vec3 tangent(double s) const;      // unit
  double curvature(double s) const;  // 1/mm

  // Arc length belonging to control point k: its piece at t = (k mod 3) / 3 (the Greville
  // abscissa), so joints get their exact arc length and handles the thirds of their piece.
  double control_point_arc_length(std::size_t k) const;
  std::size_t nearest_control_point(double s) const;

 private:
  static constexpr int intervals_per_piece = 16;

  double interval_integral(std::size_t piece, double t0, double t1) const;

  std::vector<Vec3> points_;
  std::size_t pieces_ = 0;
  std::vector<double> piece_start_;  // pieces_ + 1 entries
  std::vector<double> table_;        // per piece, intervals_per_piece + 1 cumulative lengths
};

}  // namespace zipfab::geometry::structcurve
