// SubsectionAnalysis: the paper's SSA (spec 001 §3 [E]), a candidate refinement judged on a cut
// of the scaffold instead of a full re-solve: the rods that touch the triangle (i, j, k) and the
// candidate's new nodes, with the nodes around them held where the scaffold's full solution put
// them. A small solve per candidate; the refinement loop's full re-solve is the reference.
#pragma once

#include <vector>

#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/refinement.hpp"

namespace zipfab::geometry::wire_scaffold {

struct SubsectionResult {
  std::vector<int> inner_nodes;     // i, j, k and the new nodes (the candidate's numbering)
  std::vector<int> boundary_nodes;  // their other neighbours, held at the full solution
  std::size_t rods = 0;             // in the cut
  std::size_t dof_count = 0;        // of the cut's solve
  double average_stress_MPa = 0;    // over the inner nodes
  double max_stress_MPa = 0;
  // What the refinement loop ranks by, the average stress over every node of the candidate,
  // estimated from the cut: inner nodes from the cut, the rim from the cut and its rods outside
  // it, every other node as the full solution has it (the cut leaves the rest where it was).
  double estimated_average_stress_MPa = 0;
};

class SubsectionAnalysis {
 public:
  // `solution`: the full solve of the scaffold the candidate refines (`candidate.model` keeps
  // its node numbers, new nodes after them).
  static SubsectionResult analyse(const Candidate& candidate, const FrameSolution& solution,
                                  const std::string& where);
};

}  // namespace zipfab::geometry::wire_scaffold
