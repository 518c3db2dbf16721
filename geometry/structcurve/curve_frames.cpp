#include "geometry/structcurve/curve_frames.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve {

namespace {

constexpr double deg = std::numbers::pi / 180;

// One double-reflection step: carries normal r at (x0, t0) to (x1, t1) without twist.
Vec3 transport(const Vec3& x0, const Vec3& t0, const Vec3& r0, const Vec3& x1, const Vec3& t1) {
  const Vec3 v1 = x1 - x0;
  const double c1 = dot(v1, v1);
  if (c1 < 1e-24) return r0;
  const Vec3 rl = r0 - (2 / c1) * dot(v1, r0) * v1;
  const Vec3 tl = t0 - (2 / c1) * dot(v1, t0) * v1;
  const Vec3 v2 = t1 - tl;
  const double c2 = dot(v2, v2);
  Vec3 r1 = c2 < 1e-24 ? rl : rl - (2 / c2) * dot(v2, rl) * v2;
  // Re-orthogonalise against drift over thousands of steps.
  r1 = normalized(r1 - dot(r1, t1) * t1);
  return r1;
}

Vec3 some_perpendicular(const Vec3& t) {
  // Prefer the normal closest to +Y (then +Z): a straight run along X then lies in the XY plane.
  for (const Vec3& hint : {Vec3{0, 1, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 0}}) {
    const Vec3 r = hint - dot(hint, t) * t;
    if (norm(r) > 0.1) return normalized(r);
  }
  return {0, 0, 1};
}

double wrap_near(double angle, double reference) {
  // The branch of angle (mod π: ±N_F are both "the" Frenet normal line) closest to reference.
  const double pi = std::numbers::pi;
  double k = std::round((reference - angle) / pi);
  return angle + k * pi;
}

}  // namespace

CurveFrames::CurveFrames(const BezierSpline& spline, std::vector<double> theta_deg, double step)
    : spline_(spline), theta_deg_(std::move(theta_deg)) {
  for (std::size_t k = 0; k < spline_.control_points().size(); ++k)
    theta_knots_s_.push_back(spline_.control_point_arc_length(k));
  const double length = spline_.length();
  const int intervals = std::max(8, static_cast<int>(std::ceil(length / step)));
  step_ = length / intervals;
  const int n = intervals + 1;
  samples_.resize(n);
  rmf_.resize(n);
  alpha_.assign(n, 0.0);
  defined_.assign(n, false);

  std::vector<Vec3> frenet(n);
  for (int i = 0; i < n; ++i) {
    CurveFrame& f = samples_[i];
    f.s = std::min(length, i * step_);
    const auto at = spline_.locate(f.s);
    f.origin = spline_.eval(at);
    const Vec3 d1 = spline_.first_derivative(at), d2 = spline_.second_derivative(at);
    f.tangent = spline_.tangent(f.s);
    const double speed = norm(d1);
    f.curvature = speed > 1e-12 ? norm(cross(d1, d2)) / (speed * speed * speed) : 0;
    if (f.curvature > straight_curvature) {
      defined_[i] = true;
      frenet[i] = normalized(d2 - dot(d2, f.tangent) * f.tangent);
    }
  }
  rmf_[0] = some_perpendicular(samples_[0].tangent);
  for (int i = 1; i < n; ++i)
    rmf_[i] = transport(samples_[i - 1].origin, samples_[i - 1].tangent, rmf_[i - 1],
                        samples_[i].origin, samples_[i].tangent);

  // Angle from the rotation-minimising normal to the Frenet normal, continuous along the curve.
  int previous = -1;
  for (int i = 0; i < n; ++i) {
    if (!defined_[i]) continue;
    const Vec3 b = cross(samples_[i].tangent, rmf_[i]);
    double a = std::atan2(dot(frenet[i], b), dot(frenet[i], rmf_[i]));
    if (previous >= 0) a = wrap_near(a, alpha_[previous]);
    alpha_[i] = a;
    // Fill the undefined run since the previous defined sample linearly.
    for (int j = previous + 1; j < i; ++j) {
      if (previous < 0) {
        alpha_[j] = a;
      } else {
        const double w =
            (samples_[j].s - samples_[previous].s) / (samples_[i].s - samples_[previous].s);
        alpha_[j] = alpha_[previous] + w * (a - alpha_[previous]);
      }
    }
    previous = i;
  }
  if (previous >= 0)
    for (int j = previous + 1; j < n; ++j) alpha_[j] = alpha_[previous];

  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - 1), hi = std::min(n - 1, i + 1);
    const double ds = samples_[hi].s - samples_[lo].s;
    const double rate =
        ds > 0 ? (alpha_[hi] - alpha_[lo] +
                  (theta_deg_at(samples_[hi].s) - theta_deg_at(samples_[lo].s)) * deg) /
                     ds
               : 0;
    CurveFrame full = at(samples_[i].s);
    full.twist_rate = rate;
    samples_[i] = full;
  }
}

double CurveFrames::theta_deg_at(double s) const {
  const auto& ks = theta_knots_s_;
  if (s <= ks.front()) return theta_deg_.front();
  if (s >= ks.back()) return theta_deg_.back();
  auto it = std::upper_bound(ks.begin(), ks.end(), s);
  const std::size_t k = static_cast<std::size_t>(it - ks.begin());
  const double s0 = ks[k - 1], s1 = ks[k];
  if (s1 - s0 <= 1e-12) return theta_deg_[k];
  const double w = (s - s0) / (s1 - s0);
  return theta_deg_[k - 1] + w * (theta_deg_[k] - theta_deg_[k - 1]);
}

CurveFrame CurveFrames::at(double s) const {
  const double length = spline_.length();
  s = std::clamp(s, 0.0, length);
  const int n = static_cast<int>(samples_.size());
  int i = std::clamp(static_cast<int>(std::floor(s / step_)), 0, n - 1);
  if (i == n - 1 && i > 0 && s < samples_[i].s) --i;
  CurveFrame f;
  f.s = s;
  const auto at = spline_.locate(s);
  f.origin = spline_.eval(at);
  f.tangent = spline_.tangent(s);
  const Vec3 d1 = spline_.first_derivative(at), d2 = spline_.second_derivative(at);
  const double speed = norm(d1);
  const Vec3 dT = speed > 1e-12 ? (1.0 / (speed * speed)) * (d2 - dot(d2, f.tangent) * f.tangent)
                                : Vec3{0, 0, 0};
  f.curvature = norm(dT);
  const Vec3 r = transport(samples_[i].origin, samples_[i].tangent, rmf_[i], f.origin, f.tangent);
  double alpha = alpha_[i];
  bool frenet = defined_[i];
  if (i + 1 < n) {
    const double w = (s - samples_[i].s) / std::max(1e-12, samples_[i + 1].s - samples_[i].s);
    alpha = alpha_[i] + std::clamp(w, 0.0, 1.0) * (alpha_[i + 1] - alpha_[i]);
    frenet = defined_[i] && defined_[i + 1];
  }
  const Vec3 b = cross(f.tangent, r);
  f.reference_normal = normalized(std::cos(alpha) * r + std::sin(alpha) * b);
  if (f.curvature > straight_curvature && frenet) {
    // Exactly the Frenet normal (with the continuous sign) where it is defined.
    const Vec3 nf = normalized(dT);
    f.reversed = dot(nf, f.reference_normal) < 0;
    f.reference_normal = f.reversed ? -nf : nf;
  }
  f.frenet = frenet && f.curvature > straight_curvature;
  f.theta_deg = theta_deg_at(s);
  const double theta = f.theta_deg * deg;
  const Vec3 rb = cross(f.tangent, f.reference_normal);
  f.normal = normalized(std::cos(theta) * f.reference_normal + std::sin(theta) * rb);
  f.binormal = cross(f.tangent, f.normal);
  f.curvature_in_plane = dot(dT, f.normal);
  f.curvature_out_of_plane = dot(dT, f.binormal);
  // Twist rate from the samples (set in the constructor); interpolate for other points.
  if (!samples_.empty() && samples_.back().s > 0 && i < n) f.twist_rate = samples_[i].twist_rate;
  return f;
}

}  // namespace zipfab::geometry::structcurve
