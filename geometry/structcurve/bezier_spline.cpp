#include "geometry/structcurve/bezier_spline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve {

namespace {

// 8-point Gauss–Legendre nodes and weights on [-1, 1]: exact for polynomials of degree 15,
// and |B'| of a cubic is smooth, so 16 intervals per piece reach ~1e-12 relative error.
constexpr std::array<double, 8> gl_x = {
    -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
    0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> gl_w = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};

}  // namespace

BezierSpline::BezierSpline(std::vector<Vec3> points) : points_(std::move(points)) {
  if (points_.size() < 4 || (points_.size() - 1) % 3 != 0)
    throw std::invalid_argument("BezierSpline: needs 3n+1 control points");
  pieces_ = (points_.size() - 1) / 3;
  piece_start_.assign(pieces_ + 1, 0.0);
  table_.assign(pieces_ * (intervals_per_piece + 1), 0.0);
  for (std::size_t j = 0; j < pieces_; ++j) {
    double* row = &table_[j * (intervals_per_piece + 1)];
    row[0] = 0;
    for (int k = 0; k < intervals_per_piece; ++k) {
      const double t0 = static_cast<double>(k) / intervals_per_piece;
      const double t1 = static_cast<double>(k + 1) / intervals_per_piece;
      row[k + 1] = row[k] + interval_integral(j, t0, t1);
    }
    piece_start_[j + 1] = piece_start_[j] + row[intervals_per_piece];
  }
}

Vec3 BezierSpline::eval(Location at) const {
  const Vec3* p = &points_[3 * at.piece];
  const double t = at.t, u = 1 - t;
  return u * u * u * p[0] + 3 * u * u * t * p[1] + 3 * u * t * t * p[2] + t * t * t * p[3];
}

Vec3 BezierSpline::first_derivative(Location at) const {
  const Vec3* p = &points_[3 * at.piece];
  const double t = at.t, u = 1 - t;
  return 3 * (u * u * (p[1] - p[0]) + 2 * u * t * (p[2] - p[1]) + t * t * (p[3] - p[2]));
}

Vec3 BezierSpline::second_derivative(Location at) const {
  const Vec3* p = &points_[3 * at.piece];
  const double t = at.t;
  return 6 * ((1 - t) * (p[2] - 2 * p[1] + p[0]) + t * (p[3] - 2 * p[2] + p[1]));
}

double BezierSpline::interval_integral(std::size_t piece, double t0, double t1) const {
  const double half = 0.5 * (t1 - t0), mid = 0.5 * (t1 + t0);
  double sum = 0;
  for (std::size_t i = 0; i < gl_x.size(); ++i)
    sum += gl_w[i] * norm(first_derivative({piece, mid + half * gl_x[i]}));
  return sum * half;
}

double BezierSpline::arc_length_at(Location at) const {
  const double t = std::clamp(at.t, 0.0, 1.0);
  int k = std::min(static_cast<int>(t * intervals_per_piece), intervals_per_piece - 1);
  const double t0 = static_cast<double>(k) / intervals_per_piece;
  return piece_start_[at.piece] + table_[at.piece * (intervals_per_piece + 1) + k] +
         interval_integral(at.piece, t0, t);
}

BezierSpline::Location BezierSpline::locate(double s) const {
  s = std::clamp(s, 0.0, length());
  auto it = std::upper_bound(piece_start_.begin(), piece_start_.end(), s);
  std::size_t j =
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - piece_start_.begin() - 1));
  j = std::min(j, pieces_ - 1);
  const double local = s - piece_start_[j];
  const double* row = &table_[j * (intervals_per_piece + 1)];
  int k = static_cast<int>(std::upper_bound(row, row + intervals_per_piece + 1, local) - row) - 1;
  k = std::clamp(k, 0, intervals_per_piece - 1);
  double lo = static_cast<double>(k) / intervals_per_piece;
  double hi = static_cast<double>(k + 1) / intervals_per_piece;
  const double s_lo = row[k], s_hi = row[k + 1];
  if (s_hi - s_lo <= 0) return {j, lo};
  double t = lo + (hi - lo) * (local - s_lo) / (s_hi - s_lo);
  const double t_lo = lo;
  const double target = local - s_lo;  // arc length measured from the interval start
  const double eps = 1e-12 * std::max(1.0, length());
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double f = interval_integral(j, t_lo, t) - target;
    if (std::abs(f) < eps) break;
    if (f > 0)
      hi = t;
    else
      lo = t;
    const double speed = norm(first_derivative({j, t}));
    double next = speed > 0 ? t - f / speed : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo < 1e-15) break;
    t = next;
  }
  return {j, t};
}

Vec3 BezierSpline::tangent(double s) const {
  const auto at = locate(s);
  Vec3 d = first_derivative(at);
  if (norm(d) < 1e-12) {
    // A zero derivative only at an end with a doubled point (rejected by Design); fall back to
    // the chord of the piece.
    d = points_[3 * at.piece + 3] - points_[3 * at.piece];
  }
  return normalized(d);
}

double BezierSpline::curvature(double s) const {
  const auto at = locate(s);
  const Vec3 d1 = first_derivative(at), d2 = second_derivative(at);
  const double speed = norm(d1);
  if (speed < 1e-12) return 0;
  return norm(cross(d1, d2)) / (speed * speed * speed);
}

double BezierSpline::control_point_arc_length(std::size_t k) const {
  std::size_t j = std::min(k / 3, pieces_ - 1);
  const double t = static_cast<double>(k - 3 * j) / 3.0;
  if (t >= 1.0) return piece_start_[j + 1];
  return arc_length_at({j, t});
}

std::size_t BezierSpline::nearest_control_point(double s) const {
  std::size_t best = 0;
  double best_d = 1e300;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const double d = std::abs(control_point_arc_length(k) - s);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

}  // namespace zipfab::geometry::structcurve
