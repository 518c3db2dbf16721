// ScaffoldRules: the assembly limits of spec 001 §2.5 (rods and node gaps of at least 30 mm, at
// least 35° between two rods at a connector) and the checks that list what breaks them, plus
// the clash check that keeps an added rod from passing through another.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

// The paper writes both "≥" and ">"; spec 001 §2.5 takes "≥". A value within 1e-9 (relative)
// of a limit meets it, so that splitting a 60 mm rod at its midpoint does not fail by round-off.
struct ScaffoldRules {
  double min_rod_mm = 30;     // every rod, and every pair of distinct nodes, at least this long
  double min_angle_deg = 35;  // every two rods that meet at a node at least this far apart

  // Throws zipfab::InputError "<where>: ..." for a negative or non-finite length or an angle
  // outside [0°, 180°).
  void validate(const std::string& where) const;
};

struct RuleViolation {
  std::string what;  // e.g. "rod 4 (nodes 2–7) is 21.3 mm long, under the 30 mm minimum"
};

// Every violation of `rules` in a graph whose rods join valid, distinct node indices (as
// FrameModel::validate ensures): short rods in rod order, then nodes too close together that no
// rod joins (a short rod already names its nodes), then narrow angles by node and rod pair.
std::vector<RuleViolation> rule_violations(const std::vector<Vec3>& nodes_mm,
                                           const std::vector<std::pair<int, int>>& rods,
                                           const ScaffoldRules& rules);
std::vector<RuleViolation> rule_violations(const FrameModel& model, const ScaffoldRules& rules);

// Validates the model and the rules, then throws zipfab::InputError "<where>: <the first
// violation>" (with how many more there are) if the model breaks a rule.
void require_rules(const FrameModel& model, const ScaffoldRules& rules, const std::string& where);
// The same for a bare graph (a scaffold before its section, supports and loads are known).
void require_graph_rules(const std::vector<Vec3>& nodes_mm,
                         const std::vector<std::pair<int, int>>& rods, const ScaffoldRules& rules,
                         const std::string& where);

// Each rod from index `first_rod` on that comes closer than `clearance_mm` to another rod it
// shares no node with: rods that cross or touch there, where no connector joins them. (Rods
// that share a node are the angle rule's business.)
std::vector<RuleViolation> rod_clashes(const std::vector<Vec3>& nodes_mm,
                                       const std::vector<std::pair<int, int>>& rods,
                                       double clearance_mm, std::size_t first_rod);

}  // namespace zipfab::geometry::wire_scaffold
