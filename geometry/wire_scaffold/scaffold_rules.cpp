#include "geometry/wire_scaffold/scaffold_rules.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// How far under a limit a value may be and still meet it (relative): round-off only.
constexpr double kLimitTolerance = 1e-9;

bool under(double value, double limit) {
  return value < limit * (1 - kLimitTolerance);
}

// One decimal, or more when one would round a value under the limit up to the limit itself
// ("30.0 mm long, under the 30 mm minimum" would read as no violation at all).
std::string show_under(double value, double limit) {
  for (int decimals = 1; decimals <= 6; ++decimals) {
    const std::string text = fmt::format("{:.{}f}", value, decimals);
    if (std::stod(text) < limit) return text;
  }
  return fmt::format("{}", value);
}

double distance_mm(const Vec3& a, const Vec3& b) {
  return norm(b - a);
}

// The angle between two directions, by atan2 so that it stays accurate near 0° and 180°.
double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / std::numbers::pi;
}

// Per node, the rods that meet there.
std::vector<std::vector<int>> rods_at_nodes(std::size_t node_count,
                                            const std::vector<std::pair<int, int>>& rods) {
  std::vector<std::vector<int>> at(node_count);
  for (std::size_t r = 0; r < rods.size(); ++r) {
    at[rods[r].first].push_back(static_cast<int>(r));
    at[rods[r].second].push_back(static_cast<int>(r));
  }
  return at;
}

void check_rod_lengths(const std::vector<Vec3>& nodes_mm,
                       const std::vector<std::pair<int, int>>& rods, const ScaffoldRules& rules,
                       std::vector<RuleViolation>& violations) {
  for (std::size_t r = 0; r < rods.size(); ++r) {
    const auto [a, b] = rods[r];
    const double length_mm = distance_mm(nodes_mm[a], nodes_mm[b]);
    if (under(length_mm, rules.min_rod_mm))
      violations.push_back(
          {fmt::format("rod {} (nodes {}–{}) is {} mm long, under the {} mm minimum", r, a, b,
                       show_under(length_mm, rules.min_rod_mm), rules.min_rod_mm)});
  }
}

void check_node_gaps(const std::vector<Vec3>& nodes_mm,
                     const std::vector<std::vector<int>>& rods_at,
                     const std::vector<std::pair<int, int>>& rods, const ScaffoldRules& rules,
                     std::vector<RuleViolation>& violations) {
  auto joined = [&](int a, int b) {
    return std::any_of(rods_at[a].begin(), rods_at[a].end(),
                       [&](int r) { return rods[r].first == b || rods[r].second == b; });
  };
  const int node_count = static_cast<int>(nodes_mm.size());
  for (int a = 0; a < node_count; ++a)
    for (int b = a + 1; b < node_count; ++b) {
      const double gap_mm = distance_mm(nodes_mm[a], nodes_mm[b]);
      if (under(gap_mm, rules.min_rod_mm) && !joined(a, b))
        violations.push_back(
            {fmt::format("nodes {} and {} are {} mm apart, under the {} mm minimum", a, b,
                         show_under(gap_mm, rules.min_rod_mm), rules.min_rod_mm)});
    }
}

void check_angles(const std::vector<Vec3>& nodes_mm, const std::vector<std::vector<int>>& rods_at,
                  const std::vector<std::pair<int, int>>& rods, const ScaffoldRules& rules,
                  std::vector<RuleViolation>& violations) {
  for (std::size_t node = 0; node < nodes_mm.size(); ++node) {
    const std::vector<int>& here = rods_at[node];
    // The rod's direction away from this node.
    auto away = [&](int r) {
      const int other = rods[r].first == static_cast<int>(node) ? rods[r].second : rods[r].first;
      return nodes_mm[other] - nodes_mm[node];
    };
    for (std::size_t p = 0; p < here.size(); ++p)
      for (std::size_t q = p + 1; q < here.size(); ++q) {
        const double angle = angle_deg(away(here[p]), away(here[q]));
        if (under(angle, rules.min_angle_deg))
          violations.push_back({fmt::format(
              "rods {} and {} meet at node {} at {}°, under the {}° minimum", here[p], here[q],
              node, show_under(angle, rules.min_angle_deg), rules.min_angle_deg)});
      }
  }
}

// The distance between segments p1q1 and p2q2, both of positive length (Ericson, Real-Time
// Collision Detection §5.1.9: clamp the closest pair of the two lines onto the segments).
double segment_distance_mm(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = dot(d1, d1), e = dot(d2, d2), b = dot(d1, d2);
  const double c = dot(d1, r), f = dot(d2, r);
  const double denominator = a * e - b * b;  // |d1 × d2|², zero for parallel segments
  double s = denominator > 1e-12 * a * e ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return norm((p1 + s * d1) - (p2 + t * d2));
}

}  // namespace

void ScaffoldRules::validate(const std::string& where) const {
  if (!(std::isfinite(min_rod_mm) && min_rod_mm >= 0))
    throw InputError(
        fmt::format("{}: the minimum rod length must be a finite length of 0 mm or more, got {} mm",
                    where, min_rod_mm));
  if (!(min_angle_deg >= 0 && min_angle_deg < 180))
    throw InputError(fmt::format(
        "{}: the minimum angle between rods must be from 0° up to (not including) 180°, got {}°",
        where, min_angle_deg));
}

std::vector<RuleViolation> rule_violations(const std::vector<Vec3>& nodes_mm,
                                           const std::vector<std::pair<int, int>>& rods,
                                           const ScaffoldRules& rules) {
  std::vector<RuleViolation> violations;
  const std::vector<std::vector<int>> rods_at = rods_at_nodes(nodes_mm.size(), rods);
  check_rod_lengths(nodes_mm, rods, rules, violations);
  check_node_gaps(nodes_mm, rods_at, rods, rules, violations);
  check_angles(nodes_mm, rods_at, rods, rules, violations);
  return violations;
}

std::vector<RuleViolation> rule_violations(const FrameModel& model, const ScaffoldRules& rules) {
  return rule_violations(model.nodes_mm, model.rods, rules);
}

void require_rules(const FrameModel& model, const ScaffoldRules& rules, const std::string& where) {
  model.validate(where);
  require_graph_rules(model.nodes_mm, model.rods, rules, where);
}

void require_graph_rules(const std::vector<Vec3>& nodes_mm,
                         const std::vector<std::pair<int, int>>& rods, const ScaffoldRules& rules,
                         const std::string& where) {
  rules.validate(where);
  const std::vector<RuleViolation> violations = rule_violations(nodes_mm, rods, rules);
  if (violations.empty()) return;
  const std::string more =
      violations.size() > 1 ? fmt::format(" (and {} more)", violations.size() - 1) : "";
  throw InputError(fmt::format("{}: {}{}", where, violations.front().what, more));
}

std::vector<RuleViolation> rod_clashes(const std::vector<Vec3>& nodes_mm,
                                       const std::vector<std::pair<int, int>>& rods,
                                       double clearance_mm, std::size_t first_rod) {
  std::vector<RuleViolation> clashes;
  for (std::size_t p = first_rod; p < rods.size(); ++p)
    for (std::size_t q = 0; q < p; ++q) {
      const auto [a, b] = rods[p];
      const auto [c, d] = rods[q];
      if (a == c || a == d || b == c || b == d) continue;
      const double gap_mm = segment_distance_mm(nodes_mm[a], nodes_mm[b], nodes_mm[c], nodes_mm[d]);
      if (gap_mm < clearance_mm)
        clashes.push_back({fmt::format(
            "rods {} (nodes {}–{}) and {} (nodes {}–{}) pass {:.1f} mm apart with no connector "
            "joining them, under the {} mm clearance",
            p, a, b, q, c, d, gap_mm, clearance_mm)});
    }
  return clashes;
}

}  // namespace zipfab::geometry::wire_scaffold
