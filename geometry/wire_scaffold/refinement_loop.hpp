// The refinement loop of spec 001 §3 run unattended ("pick: top"): refine the highest-stress
// node with the best-ranked candidate until no node is above yield, no candidate keeps the
// rules, or the iterations run out, with the whole history for the FEA report.
#pragma once

#include <string>
#include <vector>

#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"

namespace zipfab::geometry::wire_scaffold {

// One candidate of a step, solved in full.
struct CandidateResult {
  int type = 0;
  int i = 0, j = 0, k = 0;        // the triangle, i the node refined
  double average_stress_MPa = 0;  // over all the candidate's nodes, the new ones too
  double max_stress_MPa = 0;
  double added_length_mm = 0;
  double compliance_Nmm = 0;       // fᵀu
  bool raises_compliance = false;  // above the step's compliance before: never accepted
};

struct RefinementStep {
  int node = 0;  // the highest-stress node, refined
  double max_stress_before_MPa = 0;
  double compliance_before_Nmm = 0;
  std::vector<CandidateResult> candidates;  // ranked (rank_candidates)
  int chosen = -1;                          // index into candidates; −1: none accepted
  int compliance_rejections = 0;    // passed over for raising the compliance (all, if no choice)
  double max_stress_after_MPa = 0;  // with the choice; the step's "before" values without
  double compliance_after_Nmm = 0;
};

// What ranks a step's candidates: the paper's average nodal stress (over all nodes, the new ones
// too), or the maximum nodal stress, which is what the loop must bring under yield (the average
// favours candidates that add many lightly loaded nodes, and can raise the maximum).
enum class RankBy { average_stress, max_stress };

// "average_stress", "max_stress".
const char* to_string(RankBy rank);

enum class StopReason { below_yield, no_candidate_keeps_rules, iteration_limit };

// "below yield", "no candidate keeps the rules", "iteration limit".
const char* to_string(StopReason reason);

struct RefinementReport {
  std::vector<RefinementStep> steps;  // the last one has no choice when the rules stopped it
  StopReason stop = StopReason::below_yield;
  int stuck_node = -1;            // the node no candidate could refine (that stop only)
  int compliance_rejections = 0;  // over all steps
  RankBy rank = RankBy::average_stress;
  double max_stress_before_MPa = 0;
  double max_stress_after_MPa = 0;
  FrameModel model;  // the final scaffold and its solution
  FrameSolution solution;
};

// A refinement the design names ("the user chooses", spec 001 §3): type 1..3 of triangle
// (i, j, k), i the node refined, in the scaffold as the named refinements before it left it.
struct NamedRefinement {
  int type = 0;
  int i = 0, j = 0, k = 0;
  std::string where;  // "design.yaml:31: refine.apply[0]", for its errors
};

// Ascending average stress (by RankBy::max_stress: ascending maximum stress, then average);
// stresses within 1e-6 MPa (1 Pa, far above round-off and far below any stress that matters)
// tie and go by added length ascending, then type and triangle.
void rank_candidates(std::vector<CandidateResult>& candidates,
                     RankBy rank = RankBy::average_stress);

// The index of the first ranked candidate that does not raise the compliance; −1 if none.
int first_acceptable(const std::vector<CandidateResult>& ranked);

// Solves the model; while its max nodal stress is above yield_MPa and fewer than max_iterations
// steps were taken: builds the candidates at the highest-stress node (candidates_at), solves
// each in full, ranks them and accepts the first that does not raise the compliance (spec 001
// acceptance 6; rejections are counted). No candidate left: stop "no candidate keeps the
// rules". Throws zipfab::InputError "<where>: ..." for a model or rules that fail validation, a
// model that already breaks the rules, a non-positive yield or negative max_iterations.
RefinementReport refine(FrameModel model, double yield_MPa, const ScaffoldRules& rules,
                        int max_iterations, const std::string& where,
                        RankBy rank = RankBy::average_stress);

// The named refinements first, each a step of its own with one candidate, chosen (InputError at
// its `where` for a node that does not exist, a triangle that is not one, or a result that breaks
// the rules or passes through a rod); then the loop above, its max_iterations not counting them.
RefinementReport refine(FrameModel model, double yield_MPa, const ScaffoldRules& rules,
                        int max_iterations, const std::string& where, RankBy rank,
                        const std::vector<NamedRefinement>& named);

}  // namespace zipfab::geometry::wire_scaffold
