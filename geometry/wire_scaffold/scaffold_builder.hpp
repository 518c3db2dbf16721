// The graph of a wire scaffold (nodes and straight rods) built three ways (spec 001 §2.1–2.3): from
// a mesh simplified by Garland–Heckbert to a vertex count, from rings sampled on plane
// cross-sections and linked with least twist, or from nodes and edges given outright. Each ends
// with the assembly rules (ScaffoldRules) checked.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"

namespace zipfab::geometry::wire_scaffold {

// One cross-section: the plane through point_mm with normal `normal`, sampled at `points` (N)
// points θ_j = φ + 2πj/N of its arc-length parameter θ = 2πs/L.
struct SectionPlane {
  Vec3 point_mm;
  Vec3 normal;
  int points = 8;
  // φ. The first section takes 0 when unset; a later one unset takes the least-twist phase.
  std::optional<double> phase_deg;
};

// The results are graphs only: nodes_mm and rods set, section, supports and loads left empty
// (FrameModel::validate needs them; the caller adds them before analysis).

// Simplifies the closed mesh to at most target_vertices (Garland–Heckbert), then, while a rule is
// broken, merges two nodes at their midpoint: the ends of the shortest short rod, else the closest
// two nodes no rod joins, else the ends of the shorter rod of the narrowest angle. Throws
// zipfab::InputError "<mesh source>: at <n> vertices the scaffold cannot keep the <limit> minimum:
// <where it fails>" when a rule still fails at 4 nodes (the fewest of a closed scaffold), and for
// what simplify_to_vertices rejects.
FrameModel scaffold_auto(const TriangleMesh& mesh, std::size_t target_vertices,
                         const ScaffoldRules& rules);

// A ring of N rods per section (the longest closed contour of its plane cut), and N rungs from each
// section to the one before at equal parameters j; ring i's point j is node i·N + j, and all ring
// rods come before the rungs. Section 0's θ = 0 lies on the ray from its contour's centroid along
// reference_x projected into its plane; a later section's frame is section 0's turned by the least
// rotation (Rodrigues) taking one normal to the other, and its phase φ, which of its points is V_0
// and its orientation (the same way round or reversed) minimise Σ‖V_j − V_j(previous)‖². Throws
// zipfab::InputError "<mesh source>: ..." for no sections, N under 3 or unequal between sections, a
// plane that cuts no closed contour, a reference x along a normal, or a broken rule.
FrameModel scaffold_sections(const TriangleMesh& mesh, const std::vector<SectionPlane>& sections,
                             Vec3 reference_x, const ScaffoldRules& rules);

// Nodes and edges as given. Throws zipfab::InputError "<where>: ..." naming the first edge with a
// node index out of range, joining a node to itself or repeating an earlier edge (either way
// round), a non-finite node, or a broken rule.
FrameModel scaffold_explicit(const std::vector<Vec3>& nodes_mm,
                             const std::vector<std::pair<int, int>>& edges,
                             const ScaffoldRules& rules, const std::string& where);

}  // namespace zipfab::geometry::wire_scaffold
