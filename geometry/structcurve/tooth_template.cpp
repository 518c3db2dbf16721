#include "geometry/structcurve/tooth_template.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace zipfab::geometry::structcurve {

using ClipperLib::Paths;

namespace {

constexpr double deg = std::numbers::pi / 180;
constexpr double wall = 1.2;           // printed socket wall: three 0.4 mm lines
constexpr double min_mesh_band = 3.0;  // mesh bonded under each foot, across the curve
constexpr double snap_target = 0.4;    // mm the socket mouth must open to take the peg
constexpr double sweep_step = 0.5 * deg;
constexpr double cover = 1.2;  // revolute-b: socket covers above and below the peg

}  // namespace

Polygons2 ToothShape::all() const {
  Polygons2 out = body;
  out.insert(out.end(), peg.begin(), peg.end());
  return out;
}

ToothParams ToothTemplate::defaults(const std::string& name) {
  ToothParams p;
  p.pitch = 10;
  p.width = 24;
  p.height = name == "revolute-b" ? 8 : 6;
  return p;
}

ToothTemplate ToothTemplate::make(const std::string& name, const ToothSize& size,
                                  double tolerance) {
  ToothTemplate t;
  t.name_ = name;
  if (name == "revolute-a")
    t.kind_ = Kind::revolute_a;
  else if (name == "revolute-b")
    t.kind_ = Kind::revolute_b;
  else
    throw DesignError(
        fmt::format("template: unknown template '{}' (known: revolute-a, revolute-b)", name));
  ToothParams& p = t.params_;
  p = defaults(name);
  if (size.pitch) p.pitch = *size.pitch;
  if (size.width) p.width = *size.width;
  if (size.height) p.height = *size.height;
  p.tolerance = tolerance;
  const double g = tolerance;

  t.peg_radius_ = 0.2 * p.pitch + 0.75 * g;
  t.socket_radius_ = t.peg_radius_ + g + wall;
  t.neck_width_ = std::max(1.6, 0.16 * p.pitch);
  const double r = t.peg_radius_, rs = t.socket_radius_;

  if (p.pitch < 5 || p.pitch > 60)
    throw DesignError(fmt::format("tooth.pitch: {} mm is out of range 5 … 60 mm", p.pitch));
  const double min_width = 2 * (rs + min_mesh_band + 1.0);
  if (p.width < min_width || p.width > 200)
    throw DesignError(
        fmt::format("tooth.width: {} mm does not fit {} at pitch {} mm and tolerance {} mm: it "
                    "takes {:.1f} … 200 "
                    "mm (two sockets of radius {:.1f} mm and two mesh bands of {} mm)",
                    p.width, name, p.pitch, g, min_width, rs, min_mesh_band));
  const double outside = p.width / 2 - rs;  // from the top of a socket to the outer edge
  const double band = std::max(min_mesh_band, outside / 2);
  t.pivot_offset_ = outside - band;
  const double a = t.pivot_offset_;
  // Neighbouring sockets (across the chains) and a strut beside the next socket need room.
  const double min_pitch = std::max(
      rs + t.neck_width_ + 1.0, std::sqrt(std::max(0.0, std::pow(2 * rs + 1.0, 2) - 4 * a * a)));
  if (p.pitch < min_pitch)
    throw DesignError(
        fmt::format("tooth.pitch: {} mm is too small for {} at width {} mm and tolerance {} mm "
                    "(at least {:.1f} mm)",
                    p.pitch, name, p.width, g, min_pitch));
  const double min_height = t.kind_ == Kind::revolute_a ? 2.0 : 2 * cover + 2 * g + 1.5;
  if (p.height < min_height || p.height > 50)
    throw DesignError(fmt::format("tooth.height: {} mm is out of range {:.1f} … 50 mm for {}",
                                  p.height, min_height, name));

  // Open angle: as wide as the socket mouth allows while the printed mouth still holds the peg
  // by about snap_target (the socket snaps over the peg at the open angle).
  const double ri = r + g;
  const double beta = std::asin(std::min(1.0, (t.neck_width_ / 2 + g) / ri));
  const double mouth = 2 * std::asin(std::clamp((2 * r - snap_target) / (2 * ri), 0.0, 1.0));
  t.open_angle_ = std::clamp(mouth - 2 * beta, 15 * deg, 40 * deg);

  t.foot_bottom_ =
      rs - 0.5;  // overlaps the socket ring, clear of the neighbour socket that swings past
  const double top = p.width / 2 - a;
  t.foot_radius_ = std::max(std::hypot(p.pitch, t.foot_bottom_), top + 1.0);

  if (t.kind_ == Kind::revolute_a) {
    t.slabs_ = {{0, p.height}};
  } else {
    const double h = p.height;
    t.slabs_ = {{0, cover},
                {cover, cover + g},
                {cover + g, h - cover - g},
                {h - cover - g, h - cover},
                {h - cover, h}};
  }
  t.build();
  t.build_clearance();
  Box2 box0 = poly::bounds(t.footprint(0, false)), box1 = poly::bounds(t.footprint(1, false));
  t.u_min_ = std::min(box0.min_x, box1.min_x - p.pitch);
  t.u_max_ = std::max(box0.max_x, box1.max_x - p.pitch);
  return t;
}

Point2 ToothTemplate::pivot(int i) const {
  return {i * params_.pitch, (i & 1) ? -pivot_offset_ : pivot_offset_};
}

ToothShape ToothTemplate::shifted(const std::array<std::vector<ToothShape>, 2>& set, int i,
                                  std::size_t slab) const {
  const int parity = i & 1;
  const Rigid2 move = Rigid2::translation((i - parity) * params_.pitch, 0);
  const ToothShape& base = set[parity][slab];
  return {poly::transformed(base.body, move), poly::transformed(base.peg, move)};
}

ToothShape ToothTemplate::tooth(int i, std::size_t slab) const {
  return shifted(nominal_, i, slab);
}
ToothShape ToothTemplate::cleared_tooth(int i, std::size_t slab) const {
  return shifted(cleared_, i, slab);
}

Polygons2 ToothTemplate::footprint(int i, bool cleared) const {
  std::vector<Paths> parts;
  for (std::size_t k = 0; k < slabs_.size(); ++k)
    parts.push_back(poly::to_paths((cleared ? cleared_tooth(i, k) : tooth(i, k)).all()));
  return poly::to_polygons(poly::unite_all(parts));
}

Polygon2 ToothTemplate::foot_outline() const {
  // A band on the mesh side, bounded by an arc about e0 on the left (the contact with tooth -2,
  // which it slides along while swinging) and about e2 on the right (tooth 2's).
  const double a = pivot_offset_, rho = foot_radius_;
  const double y0 = foot_bottom_, y1 = params_.width / 2 - a;
  const Point2 e0 = pivot(0), e2 = pivot(2);
  Polygon2 foot;
  const double psi_bottom = std::numbers::pi - std::asin(y0 / rho);
  const double psi_top = std::numbers::pi - std::asin(y1 / rho);
  const int arc_points = 48;
  for (int k = 0; k <= arc_points; ++k) {  // right arc, bottom to top
    const double psi = psi_bottom + (psi_top - psi_bottom) * k / arc_points;
    foot.push_back({e2.x + rho * std::cos(psi), a + rho * std::sin(psi)});
  }
  for (int k = 0; k <= arc_points; ++k) {  // left arc, top to bottom
    const double psi = psi_top + (psi_bottom - psi_top) * k / arc_points;
    foot.push_back({e0.x + rho * std::cos(psi), a + rho * std::sin(psi)});
  }
  return foot;
}

ToothShape ToothTemplate::carved(const ToothShape& blank,
                                 const std::array<std::vector<ToothShape>, 2>& current,
                                 std::size_t slab) const {
  const Point2 e0 = pivot(0);
  double reach_radius = 0;
  for (const auto& polygon : blank.all())
    for (const auto& q : polygon)
      reach_radius = std::max(reach_radius, std::hypot(q.x - e0.x, q.y - e0.y));
  // Only what comes within the blank's reach of e0 can meet it while turning about e0.
  const Paths reach = poly::to_paths({poly::circle(e0, reach_radius + 0.5, 192)});
  std::vector<Paths> swept;
  for (int j = -1; j >= -4; --j) {
    const Paths near = poly::intersect(poly::to_paths(shifted(current, j, slab).all()), reach);
    if (near.empty()) continue;
    swept.push_back(poly::swept(poly::to_polygons(near), e0, 0, -open_angle_, sweep_step));
  }
  const Paths region = poly::unite_all(swept);
  auto carve = [&](const Polygons2& part) {
    return poly::to_polygons(poly::simplified(poly::subtract(poly::to_paths(part), region), 0.001));
  };
  return ToothShape{carve(blank.body), carve(blank.peg)};
}

void ToothTemplate::build() {
  const double p = params_.pitch, a = pivot_offset_, r = peg_radius_, rs = socket_radius_;
  const double w = neck_width_;
  const Point2 e0 = pivot(0), e1 = pivot(1);
  const double y0 = foot_bottom_;

  const Polygon2 foot = foot_outline();
  // Strut: from inside the foot, just left of the next joint, down to the peg at e1.
  const double v_top = a + y0 + 1.0;
  // Tooth -1's strut (the mirror of this one) reaches e0 from its foot at (-0.3 - w/2, -v_top).
  neck_direction_a_ = std::atan2(-v_top - a, -0.3 - w / 2);
  const Polygon2 strut = {
      {e1.x - w / 2, e1.y}, {e1.x + w / 2, e1.y}, {p - 0.3, v_top}, {p - 0.3 - w, v_top}};
  const Polygon2 ring = poly::circle(e0, rs, 96);
  const Polygon2 peg = poly::circle(e1, r, 96);

  const Paths mid_body = poly::unite(poly::to_paths({foot, ring, strut}));
  const Paths cover_body = poly::unite(
      poly::to_paths({foot, ring}),
      poly::subtract(poly::to_paths({strut}), poly::to_paths({poly::circle(e1, rs, 96)})));

  enum class Role { middle, cover, gap };
  std::vector<Role> roles;
  if (kind_ == Kind::revolute_a)
    roles = {Role::middle};
  else
    roles = {Role::cover, Role::gap, Role::middle, Role::gap, Role::cover};
  const std::size_t n = roles.size();
  std::array<std::vector<ToothShape>, 2> current;
  for (int parity = 0; parity < 2; ++parity) current[parity].resize(n);

  auto blank = [&](Role role) {
    ToothShape shape;
    if (role == Role::cover) {
      shape.body = poly::to_polygons(cover_body);
    } else {
      shape.body = poly::to_polygons(mid_body);
      shape.peg = {peg};
    }
    return shape;
  };
  auto set_tooth0 = [&](std::size_t slab, const ToothShape& shape) {
    current[0][slab] = shape;
    current[1][slab] = {poly::mirrored_v(shape.body, p), poly::mirrored_v(shape.peg, p)};
  };
  for (std::size_t k = 0; k < n; ++k)
    if (roles[k] != Role::gap) set_tooth0(k, blank(roles[k]));

  // Fixed point: each tooth is its blank minus its earlier neighbours' sweep; the neighbours'
  // parts that matter are not cut by their own earlier neighbours, so a few rounds settle it.
  for (int round = 0; round < 2; ++round) {
    for (std::size_t k = 0; k < n; ++k) {
      if (roles[k] == Role::gap) continue;
      if (k + 1 == n && roles[k] == roles[0] && n > 1) {  // the top cover is the bottom one
        set_tooth0(k, current[0][0]);
        continue;
      }
      set_tooth0(k, carved(blank(roles[k]), current, k));
    }
  }
  // Gap slabs (revolute-b): the socket as in the middle, no peg and no neck near the next joint,
  // so the peg has `tolerance` of room under and over it.
  for (std::size_t k = 0; k < n; ++k) {
    if (roles[k] != Role::gap) continue;
    const std::size_t middle = 2;
    ToothShape gap{poly::to_polygons(poly::subtract(poly::to_paths(current[0][middle].body),
                                                    poly::to_paths({poly::circle(e1, rs, 96)}))),
                   {}};
    set_tooth0(k, gap);
  }
  nominal_ = current;
}

void ToothTemplate::build_clearance() {
  // Each tooth minus its earlier neighbours inflated by the tolerance (a hair more, since round
  // offsets are polygons inside the true circle).
  const double grow = params_.tolerance + 0.005;
  const double p = params_.pitch;
  cleared_ = nominal_;
  for (int round = 0; round < 2; ++round) {
    for (std::size_t k = 0; k < slabs_.size(); ++k) {
      if (slabs_.size() == 5 && k >= 3) {  // revolute-b: slabs 3, 4 repeat slabs 1, 0
        cleared_[0][k] = cleared_[0][4 - k];
        cleared_[1][k] = cleared_[1][4 - k];
        continue;
      }
      std::vector<Paths> grown;
      for (int j = -1; j >= -4; --j)
        grown.push_back(poly::offset(poly::to_paths(shifted(cleared_, j, k).all()), grow));
      const Paths region = poly::unite_all(grown);
      const ToothShape& n0 = nominal_[0][k];
      auto clear = [&](const Polygons2& part) {
        return poly::to_polygons(
            poly::simplified(poly::subtract(poly::to_paths(part), region), 0.001));
      };
      ToothShape c{clear(n0.body), clear(n0.peg)};
      cleared_[0][k] = c;
      cleared_[1][k] = {poly::mirrored_v(c.body, p), poly::mirrored_v(c.peg, p)};
    }
  }
}

}  // namespace zipfab::geometry::structcurve
