// The refinements of spec 001 §3 (Shape Structuralizer's three ways to brace a triangle
// V_i V_j V_k around an overstressed node V_i) as candidate frames, and the candidates at a node
// that keep the scaffold's rules.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"

namespace zipfab::geometry::wire_scaffold {

// One refinement of triangle (i, j, k), i the node refined. The model keeps every old node
// index; new nodes are appended and carry no load and no support. A new node on rod i–j or i–k
// splits it: the old rod becomes its part at the rod's first node, the other part is appended.
//   type 1: new_nodes = {V_ij, V_ik, V_c}: V_ij = V_i + α(V_j − V_i), α = S_j / (S_j + S_i),
//           V_ik likewise with β = S_k / (S_k + S_i), V_c where lines V_ij V_k and V_ik V_j
//           cross; V_c linked to V_i, V_j, V_k, V_ij and V_ik (+3 nodes, +7 rods);
//   type 2: new_nodes = {V_c}, the centroid, linked to V_i, V_j and V_k (+1 node, +3 rods);
//   type 3: new_nodes = {M_ij, M_ik}, the midpoints of V_i V_j and V_i V_k, linked to each other
//           (+2 nodes, +3 rods).
struct Candidate {
  int type = 0;
  int i = 0, j = 0, k = 0;
  FrameModel model;
  double added_length_mm = 0;  // of the new links; a split adds none
  std::vector<int> new_nodes;
  std::size_t first_link_rod = 0;  // rods from here on are the new links
};

// The point where lines p1–q1 and p2–q2 cross, for two non-parallel lines in one plane: the
// least-squares solution of p1 + s (q1 − p1) = p2 + t (q2 − p2), the midpoint of the two
// lines' closest points (so the round-off off the plane does not matter).
Vec3 line_crossing(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2);

// Refinement `type` (1..3) of triangle (i, j, k) with the nodal stresses `node_stress_MPa`
// (one per node); no value when rod i–j or i–k is missing, the triangle is degenerate (j, i
// and k on one line) or the type is not 1..3. Where S_i + S_j = 0, α is 1/2 (likewise β).
// The rules are not checked here.
std::optional<Candidate> make_candidate(const FrameModel& model,
                                        const std::vector<double>& node_stress_MPa, int type, int i,
                                        int j, int k);

// The candidates at `node`: its neighbours (nodes a rod joins it to) by stress, highest first;
// the pairs (j, k) of them that make a proper triangle with it, by S_j + S_k, highest first,
// the first three (the first is the paper's region of interest: the two highest-stress
// neighbours); the three types on each. Dropped: those that break `rules`, and those with a new
// rod that passes closer than a rod diameter to a rod it shares no node with. A model that
// already breaks the rules has no candidates. Order: by triangle, then type.
std::vector<Candidate> candidates_at(const FrameModel& model, const FrameSolution& solution,
                                     int node, const ScaffoldRules& rules);

}  // namespace zipfab::geometry::wire_scaffold
