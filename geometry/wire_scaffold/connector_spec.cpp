#include "geometry/wire_scaffold/connector_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

constexpr double kMinWall_mm = 2.0;
constexpr double kWallPerDiameter = 0.4;
constexpr double kMinSocketDepth_mm = 10.0;
constexpr double kSocketDepthPerDiameter = 2.5;
// Two rods closer than this leave along one line: no stop radius separates their bores.
constexpr double kSameLine_deg = 0.01;
// Directions tried for the label (a Fibonacci sphere), about 3° apart, then refined locally.
constexpr int kLabelSamples = 4096;

double to_rad(double deg) {
  return deg * std::numbers::pi / 180;
}
double to_deg(double rad) {
  return rad * 180 / std::numbers::pi;
}

// By atan2, which stays accurate near 0° and 180°.
double angle_deg(const Vec3& a, const Vec3& b) {
  return to_deg(std::atan2(norm(cross(a, b)), dot(a, b)));
}

void check_parameters(double fit_clearance_mm, double min_angle_deg, const std::string& where) {
  if (!(fit_clearance_mm >= 0 && fit_clearance_mm <= 1))
    throw InputError(fmt::format("{}: the fit clearance must be in [0, 1] mm, got {} mm", where,
                                 fit_clearance_mm));
  if (!(min_angle_deg > 0 && min_angle_deg < 180))
    throw InputError(fmt::format("{}: the minimum rod angle must be in (0°, 180°), got {}°", where,
                                 min_angle_deg));
}

// The smallest angle between two rods at the node; `fallback` when a single rod ends there.
double smallest_angle_deg(const ConnectorSpec& spec, double fallback, const std::string& where) {
  double smallest = 180;
  for (std::size_t i = 0; i < spec.valence(); ++i)
    for (std::size_t j = i + 1; j < spec.valence(); ++j) {
      const double angle = angle_deg(spec.directions[i], spec.directions[j]);
      if (angle < kSameLine_deg)
        throw InputError(
            fmt::format("{}: rods {} and {} leave node {} along the same line ({:.3f}° apart): "
                        "their sleeves would be one",
                        where, spec.rods[i], spec.rods[j], spec.node, angle));
      smallest = std::min(smallest, angle);
    }
  return spec.valence() < 2 ? fallback : smallest;
}

// The stop radius of spec 001 §5. Rods nearly in line (θ_min near 180°) would push it to zero; the
// spec asks for "r_s ≥", so it keeps half a wall: opposite bores stay a wall apart.
double stop_radius_mm(const ConnectorSpec& spec) {
  const double r_s = (spec.rod_diameter_mm / 2 + spec.fit_clearance_mm + spec.wall_mm / 2) /
                     std::tan(to_rad(spec.min_angle_deg) / 2);
  return std::max(r_s, spec.wall_mm / 2);
}

// Any unit vector perpendicular to `a` (unit).
Vec3 perpendicular(const Vec3& a) {
  const Vec3 other = std::abs(a.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(a, other));
}

// How close `u` comes to a rod: the largest cosine, smaller is farther.
double nearest_rod_cos(const Vec3& u, const std::vector<Vec3>& directions) {
  double nearest = -1;
  for (const Vec3& a : directions) nearest = std::max(nearest, dot(u, a));
  return nearest;
}

// The direction that maximises the smallest angle to any of `directions`: the best of a Fibonacci
// sphere, then a pattern search with halving steps. Deterministic, so a node's part is the same on
// every run.
Vec3 farthest_direction(const std::vector<Vec3>& directions) {
  if (directions.size() == 1) return -directions.front();
  Vec3 best{0, 0, 1};
  double best_cos = 2;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < kLabelSamples; ++i) {
    const double z = 1 - (2 * i + 1.0) / kLabelSamples;
    const double r = std::sqrt(1 - z * z);
    const Vec3 u{r * std::cos(golden * i), r * std::sin(golden * i), z};
    const double c = nearest_rod_cos(u, directions);
    if (c < best_cos) {
      best = u;
      best_cos = c;
    }
  }
  for (double step = to_rad(2); step > to_rad(0.01); step /= 2) {
    bool moved = true;
    while (moved) {
      moved = false;
      const Vec3 e1 = perpendicular(best);
      const Vec3 e2 = cross(best, e1);
      for (const Vec3& e : {e1, -e1, e2, -e2}) {
        const Vec3 u = normalized(best + std::tan(step) * e);
        const double c = nearest_rod_cos(u, directions);
        if (c < best_cos - 1e-12) {
          best = u;
          best_cos = c;
          moved = true;
        }
      }
    }
  }
  return best;
}

// How far below the centre (along `down`) the sleeves reach: each sleeve runs from the centre to
// its end, so it reaches max(0, end·cos α) + r·sin α, with α its angle to down.
double sleeves_reach_mm(const ConnectorSpec& spec, const Vec3& down) {
  double reach = 0;
  for (const Vec3& a : spec.directions) {
    const double c = std::clamp(dot(a, down), -1.0, 1.0);
    const double s = std::sqrt(1 - c * c);
    reach = std::max(reach, std::max(0.0, spec.sleeve_end_mm() * c) + spec.sleeve_radius_mm() * s);
  }
  return reach;
}

// The flat's depth (ConnectorSpec::flat_depth_mm): as large a flat as leaves 0.7 of the hub's
// radius below the centre and keeps 0.2 mm off every sleeve; none if that leaves under 0.3 mm.
double flat_depth_mm(const ConnectorSpec& spec) {
  const double hub = spec.hub_radius_mm();
  const double depth = std::max(0.7 * hub, sleeves_reach_mm(spec, spec.down_direction) + 0.2);
  return depth > hub - 0.3 ? hub : depth;
}

// The most vertical sleeve, up or down (the first of equals).
std::size_t most_vertical(const std::vector<Vec3>& directions) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < directions.size(); ++i)
    if (std::abs(directions[i].z) > std::abs(directions[best].z) + 1e-12) best = i;
  return best;
}

ConnectorSpec node_spec(const FrameModel& model, int node, const std::vector<int>& rods,
                        double fit_clearance_mm, double min_angle_deg, const std::string& where) {
  ConnectorSpec spec;
  spec.node = node;
  spec.centre_mm = model.nodes_mm[node];
  spec.rods = rods;
  for (int r : rods) {
    const auto [a, b] = model.rods[r];
    spec.directions.push_back(normalized(model.nodes_mm[a == node ? b : a] - spec.centre_mm));
  }
  const double d = model.section.diameter_mm;
  spec.rod_diameter_mm = d;
  spec.fit_clearance_mm = fit_clearance_mm;
  spec.wall_mm = std::max(kMinWall_mm, kWallPerDiameter * d);
  spec.bore_mm = d + fit_clearance_mm;
  spec.socket_depth_mm = std::max(kMinSocketDepth_mm, kSocketDepthPerDiameter * d);
  spec.min_angle_deg = smallest_angle_deg(spec, min_angle_deg, where);
  spec.stop_radius_mm = stop_radius_mm(spec);
  spec.down_direction = farthest_direction(spec.directions);
  spec.flat_depth_mm = flat_depth_mm(spec);
  std::vector<Vec3> avoid = spec.directions;
  avoid.push_back(spec.down_direction);
  spec.label_direction = farthest_direction(avoid);
  spec.up_sleeve = most_vertical(spec.directions);
  return spec;
}

}  // namespace

std::vector<ConnectorSpec> connector_specs(const FrameModel& model, double fit_clearance_mm,
                                           double min_angle_deg, const std::string& where) {
  model.validate(where);
  check_parameters(fit_clearance_mm, min_angle_deg, where);
  std::vector<std::vector<int>> rods_at(model.nodes_mm.size());
  for (std::size_t r = 0; r < model.rods.size(); ++r) {
    rods_at[model.rods[r].first].push_back(static_cast<int>(r));
    rods_at[model.rods[r].second].push_back(static_cast<int>(r));
  }
  std::vector<ConnectorSpec> specs;
  specs.reserve(rods_at.size());
  for (std::size_t node = 0; node < rods_at.size(); ++node) {
    if (rods_at[node].empty())
      throw InputError(
          fmt::format("{}: no rod ends at node {}: its connector would hold nothing", where, node));
    specs.push_back(node_spec(model, static_cast<int>(node), rods_at[node], fit_clearance_mm,
                              min_angle_deg, where));
  }
  for (std::size_t r = 0; r < model.rods.size(); ++r) cut_length_mm(model, specs, r, where);
  return specs;
}

double cut_length_mm(const FrameModel& model, const std::vector<ConnectorSpec>& specs,
                     std::size_t rod, const std::string& where) {
  if (rod >= model.rods.size() || specs.size() != model.nodes_mm.size())
    throw std::invalid_argument("cut_length_mm: rod out of range or specs not one per node");
  const auto [a, b] = model.rods[rod];
  const double centres_mm = norm(model.nodes_mm[b] - model.nodes_mm[a]);
  const double stop_a_mm = specs[a].stop_radius_mm;
  const double stop_b_mm = specs[b].stop_radius_mm;
  const double cut_mm = centres_mm - stop_a_mm - stop_b_mm;
  if (!(cut_mm > 0))
    throw InputError(
        fmt::format("{}: rod {} (node {} to node {}) is {:.3f} mm between centres, but the stops "
                    "of its connectors take {:.3f} mm + {:.3f} mm: its cut length would be "
                    "{:.3f} mm (thinner rods, wider angles or longer rods leave more)",
                    where, rod, a, b, centres_mm, stop_a_mm, stop_b_mm, cut_mm));
  return cut_mm;
}

}  // namespace zipfab::geometry::wire_scaffold
