#include "geometry/structcurve/tooth_chain.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/prism_builder.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::structcurve {

ToothChain ToothChain::lay_out(const ToothTemplate& t, const CurveFrames& frames) {
  ToothChain chain;
  chain.template_ = &t;
  chain.frames_ = &frames;
  const double length = frames.length();
  const double extent = t.u_max() - t.u_min();
  const double p = t.pitch();
  const int n =
      length >= extent ? static_cast<int>(std::floor((length - extent) / p + 1e-9)) + 1 : 0;
  if (n < 3)
    throw DesignError(
        fmt::format("spline: the curve is {:.1f} mm long; {} teeth of pitch {} mm need at least "
                    "{:.1f} mm for three",
                    length, t.name(), p, extent + 2 * p));
  const double spare = length - extent - (n - 1) * p;
  chain.s0_ = -t.u_min() + spare / 2;
  chain.occupied_begin_ = chain.s0_ + t.u_min();
  chain.occupied_end_ = chain.s0_ + (n - 1) * p + t.u_max();
  for (int i = 0; i < n; ++i) {
    ChainTooth tooth;
    tooth.index = i;
    tooth.chain = ToothTemplate::chain_of(i);
    tooth.s = chain.s0_ + i * p;
    tooth.frame = frames.at(tooth.s);
    const Point2 e = t.pivot(i);
    tooth.pivot = tooth.frame.origin + e.y * tooth.frame.normal;
    chain.teeth_.push_back(tooth);
  }
  return chain;
}

std::size_t ToothChain::count_in_chain(int c) const {
  std::size_t count = 0;
  for (const auto& tooth : teeth_) count += tooth.chain == c;
  return count;
}

CurvatureSummary ToothChain::curvature_summary() const {
  CurvatureSummary out;
  for (const auto& f : frames_->samples()) {
    if (f.s < occupied_begin_ || f.s > occupied_end_) continue;
    auto track = [&](double value, double& best, double& at) {
      if (std::abs(value) > best) {
        best = std::abs(value);
        at = f.s;
      }
    };
    track(f.curvature, out.max_curvature, out.max_curvature_s);
    track(f.curvature_in_plane, out.max_in_plane, out.max_in_plane_s);
    track(f.curvature_out_of_plane, out.max_out_of_plane, out.max_out_of_plane_s);
    track(f.twist_rate, out.max_twist, out.max_twist_s);
  }
  return out;
}

void ToothChain::check_curvature(const CurvatureLimits& limits, const Design& design) const {
  const auto& t = *template_;
  auto fail = [&](double s, const std::string& what, double value, double limit, bool is_twist) {
    const std::size_t k = frames_->spline().nearest_control_point(s);
    const std::string shown =
        is_twist ? fmt::format("{:.4f} rad/mm ({:.2f}°/mm)", value, value * 180 / 3.14159265358979)
                 : fmt::format("{:.4f} /mm (radius {:.1f} mm)", value, 1 / value);
    const std::string allowed =
        is_twist ? fmt::format("{:.4f} rad/mm ({:.2f}°/mm)", limit, limit * 180 / 3.14159265358979)
                 : fmt::format("{:.4f} /mm (radius {:.1f} mm)", limit, 1 / limit);
    throw DesignError(fmt::format(
        "{}: {} {} at arc length {:.1f} mm of {:.1f} mm exceeds the limit of {} ({}: pitch {} mm, "
        "width {} mm, height {} mm, tolerance {} mm); teeth would penetrate their neighbours' "
        "socket walls there. Ease the curve near that control point, or split the design there.",
        design.point_location(k), what, shown, s, frames_->length(), allowed, t.name(), t.pitch(),
        t.params().width, t.params().height, t.tolerance()));
  };
  for (const auto& f : frames_->samples()) {
    if (f.s < occupied_begin_ || f.s > occupied_end_) continue;
    if (std::abs(f.curvature_in_plane) > limits.in_plane)
      fail(f.s, "bending in the zipper plane", std::abs(f.curvature_in_plane), limits.in_plane,
           false);
    if (std::abs(f.curvature_out_of_plane) > limits.out_of_plane)
      fail(f.s, "bending out of the zipper plane", std::abs(f.curvature_out_of_plane),
           limits.out_of_plane, false);
    if (std::abs(f.twist_rate) > limits.twist)
      fail(f.s, "twist", std::abs(f.twist_rate), limits.twist, true);
  }
}

Vec3 ToothChain::place(Point2 q, double w) const {
  const CurveFrame f = frames_->at(s0_ + q.x);
  // Beyond the ends the frame is extended straight along the tangent.
  const double s = s0_ + q.x;
  const double beyond = s < 0 ? s : (s > frames_->length() ? s - frames_->length() : 0);
  return f.origin + beyond * f.tangent + q.y * f.normal + w * f.binormal;
}

TriangleMesh ToothChain::assembled_mesh(bool cleared) const {
  TriangleMesh mesh("assembled");
  const auto& t = *template_;
  for (const auto& tooth : teeth_) {
    const int i = tooth.index;
    const Point2 base = t.pivot(i + 1);
    const CurveFrame bf = frames_->at(s0_ + base.x);
    for (std::size_t k = 0; k < t.slabs().size(); ++k) {
      const ToothShape shape = cleared ? t.cleared_tooth(i, k) : t.tooth(i, k);
      const ToothSlab slab = t.slabs()[k];
      PrismBuilder::add(mesh, poly::densified(shape.body, 0.6), slab.w0, slab.w1,
                        [&](Point2 q, double w) { return place(q, w); });
      // The peg: rigid, with the frame at its centre.
      PrismBuilder::add(mesh, shape.peg, slab.w0, slab.w1, [&](Point2 q, double w) {
        return bf.origin + (q.x - base.x) * bf.tangent + q.y * bf.normal + w * bf.binormal;
      });
    }
  }
  return mesh;
}

}  // namespace zipfab::geometry::structcurve
