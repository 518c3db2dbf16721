// SSA: a cut held at the full solution reproduces it exactly; on the paper's lattices it ranks
// the candidates' top as the full re-solve does (spec 001 §6 check 10), on far fewer DOFs.
#include "geometry/wire_scaffold/subsection_analysis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/input_error.hpp"
#include "geometry/wire_scaffold/benchmark_lattice.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using namespace test;

int max_stress_node(const FrameSolution& solution) {
  const auto& S = solution.node_stress_MPa;
  return static_cast<int>(std::max_element(S.begin(), S.end()) - S.begin());
}

double average(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

TEST(FrameSolverPrescribed, HeldNodesMoveAsGivenAndTheRestFollows) {
  // A cantilever with its root held turned: the tip moves as the rigid turn says.
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {300, 0, 0}};
  model.rods = {{0, 1}};
  model.section = steel_3175();
  PrescribedNode root{0, {}};
  root.displacement = {0, 0, 0.5, 0, -0.001, 0};  // lifted 0.5 mm, turned about Y
  model.prescribed = {root};
  const FrameSolution solution = FrameSolver::solve(model, "t");
  EXPECT_NEAR(solution.displacement[1][2], 0.5 + 0.001 * 300, 1e-12);  // −θy·x lifts the tip
  EXPECT_NEAR(solution.displacement[1][4], -0.001, 1e-15);
  EXPECT_NEAR(solution.node_stress_MPa[1], 0, 1e-9);  // a rigid motion: no stress
  model.supports = {{0, Support::pinned}};
  EXPECT_THROW(FrameSolver::solve(model, "t"), InputError);  // supported and prescribed
}

TEST(SubsectionAnalysis, ACutHeldAtTheFullSolutionReproducesIt) {
  const FrameModel model = benchmark_lattice(3, 100, 400);
  const FrameSolution solution = FrameSolver::solve(model, "lattice");
  const int node = max_stress_node(solution);
  // A "candidate" that adds nothing: the cut must give the full solution's stresses exactly.
  const auto candidates = candidates_at(model, solution, node, ScaffoldRules{});
  ASSERT_FALSE(candidates.empty());
  Candidate unchanged = candidates.front();
  unchanged.model = model;
  unchanged.new_nodes.clear();
  const SubsectionResult cut = SubsectionAnalysis::analyse(unchanged, solution, "lattice");
  double largest = 0;
  for (int inner : cut.inner_nodes) {
    const double full_MPa = solution.node_stress_MPa[static_cast<std::size_t>(inner)];
    largest = std::max(largest, full_MPa);
  }
  EXPECT_NEAR(cut.max_stress_MPa, largest, 1e-9 * largest);
  EXPECT_FALSE(cut.boundary_nodes.empty());
  EXPECT_LT(cut.dof_count, solution.dof_count);
}

TEST(SubsectionAnalysis, OnThePapersLatticesItPicksTheFullReSolvesTopCandidate) {
  for (int k = 2; k <= 4; ++k) {
    const FrameModel model = benchmark_lattice(k, 100, 400);
    const FrameSolution solution = FrameSolver::solve(model, "lattice");
    const auto candidates =
        candidates_at(model, solution, max_stress_node(solution), ScaffoldRules{});
    ASSERT_FALSE(candidates.empty()) << "k " << k;
    std::size_t ssa_top = 0;
    std::vector<double> full_average_of;
    double full_best = 1e300, ssa_best = 1e300;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const double full_average =
          average(FrameSolver::solve(candidates[c].model, "lattice").node_stress_MPa);
      const SubsectionResult ssa = SubsectionAnalysis::analyse(candidates[c], solution, "lattice");
      EXPECT_EQ(ssa.inner_nodes.size(), 3 + candidates[c].new_nodes.size());
      // At k = 2 every node touches the triangle: the cut is the whole lattice.
      if (k > 2) {
        EXPECT_LT(ssa.dof_count, 6 * candidates[c].model.nodes_mm.size()) << "k " << k;
      }
      full_average_of.push_back(full_average);
      full_best = std::min(full_best, full_average);
      if (ssa.estimated_average_stress_MPa < ssa_best)
        ssa_best = ssa.estimated_average_stress_MPa, ssa_top = c;
    }
    // Mirror-image candidates tie exactly: SSA's pick must be one of the full re-solve's best.
    EXPECT_LE(full_average_of[ssa_top], full_best * (1 + 1e-9))
        << "k " << k << ": " << candidates.size() << " candidates";
  }
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold
