// bench/scaffold: the wire_scaffold frame solve on the k×k×k lattices of Shape Structuralizer's
// Table 1 (k = 2..5: 8, 27, 64, 125 nodes), timed best of N against the paper: the whole
// lattice against its "without SSA" times, and a candidate's subsection (SSA) against its SSA
// times; and whether SSA picks the candidate the full re-solve picks. Run by hand.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <numeric>
#include <vector>

#include "geometry/wire_scaffold/benchmark_lattice.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/refinement.hpp"
#include "geometry/wire_scaffold/subsection_analysis.hpp"

using namespace zipfab::geometry;
using namespace zipfab::geometry::wire_scaffold;

namespace {

constexpr double kMinTiming_s = 0.5;
constexpr int kMinRuns = 5;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The best time of `run` over at least kMinRuns runs and kMinTiming_s seconds.
template <typename Run>
double best_of(Run run) {
  double best_s = 1e300, total_s = 0;
  for (int runs = 0; runs < kMinRuns || total_s < kMinTiming_s; ++runs) {
    const auto start = std::chrono::steady_clock::now();
    run();
    const double run_s = seconds_since(start);
    best_s = std::min(best_s, run_s);
    total_s += run_s;
  }
  return best_s;
}

// The candidates at the most stressed node, each judged by a full re-solve (ranked as the
// refinement loop does: by the average over all nodes) and by SSA (that average estimated from
// its cut);
// whether the two pick the same top candidate, and the best time of SSA for the top one.
struct SsaRow {
  std::size_t candidates = 0;
  bool same_top = false;
  double ssa_s = 0;
  std::size_t ssa_dofs = 0;
};

SsaRow compare_ssa(const FrameModel& model, const FrameSolution& solution) {
  const auto& S = solution.node_stress_MPa;
  const int node = static_cast<int>(std::max_element(S.begin(), S.end()) - S.begin());
  const auto candidates = candidates_at(model, solution, node, ScaffoldRules{});
  SsaRow row;
  row.candidates = candidates.size();
  if (candidates.empty()) return row;
  std::size_t ssa_top = 0;
  std::vector<double> full_average_of;
  double full_best = 1e300, ssa_best = 1e300;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const FrameSolution full = FrameSolver::solve(candidates[c].model, "bench/scaffold");
    const double full_average =
        std::accumulate(full.node_stress_MPa.begin(), full.node_stress_MPa.end(), 0.0) /
        static_cast<double>(full.node_stress_MPa.size());
    const SubsectionResult ssa = SubsectionAnalysis::analyse(candidates[c], solution, "bench");
    full_average_of.push_back(full_average);
    full_best = std::min(full_best, full_average);
    if (ssa.estimated_average_stress_MPa < ssa_best)
      ssa_best = ssa.estimated_average_stress_MPa, ssa_top = c;
    row.ssa_dofs = ssa.dof_count;
  }
  // Mirror-image candidates tie exactly: SSA agrees when it picks one of the full re-solve's best.
  row.same_top = full_average_of[ssa_top] <= full_best * (1 + 1e-9);
  const Candidate& top = candidates[ssa_top];
  row.ssa_s = best_of([&] { SubsectionAnalysis::analyse(top, solution, "bench/scaffold"); });
  return row;
}

}  // namespace

int main() {
  // Table 1 of the paper (hardware not stated): SSA and "without SSA" seconds.
  const double paper_ssa_s[] = {0.021, 0.234, 1.314, 4.822};
  const double paper_full_s[] = {0.033, 0.421, 3.380, 10.610};
  std::cout << fmt::format(
      "{:>5} {:>5} {:>9} {:>11} {:>10} {:>8} | {:>5} {:>10} {:>10} {:>8} "
      "{:>6} {:>5}\n",
      "nodes", "rods", "size", "full (s)", "paper (s)", "paper/us", "cands", "ssa (s)", "paper (s)",
      "paper/us", "dofs", "same");
  bool all_faster = true, all_same = true;
  for (int k = 2; k <= 5; ++k) {
    const FrameModel model = benchmark_lattice(k);
    FrameSolution solution;
    const double full_s = best_of([&] { solution = FrameSolver::solve(model, "bench/scaffold"); });
    const SsaRow ssa = compare_ssa(model, solution);
    all_faster = all_faster && full_s < paper_full_s[k - 2] &&
                 (ssa.candidates == 0 || ssa.ssa_s < paper_ssa_s[k - 2]);
    all_same = all_same && (ssa.candidates == 0 || ssa.same_top);
    std::cout << fmt::format(
        "{:>5} {:>5} {:>9} {:>11.3e} {:>10.3f} {:>8.0f} | {:>5} {:>10.3e} {:>10.3f} {:>8.0f} {:>6} "
        "{:>5}\n",
        model.nodes_mm.size(), model.rods.size(), solution.dof_count * solution.dof_count, full_s,
        paper_full_s[k - 2], paper_full_s[k - 2] / full_s, ssa.candidates, ssa.ssa_s,
        paper_ssa_s[k - 2], ssa.ssa_s > 0 ? paper_ssa_s[k - 2] / ssa.ssa_s : 0.0, ssa.ssa_dofs,
        ssa.same_top ? "yes" : "no");
  }
  std::cout << "full: the lattice solved whole; ssa: the top candidate's subsection (cut) solved\n"
            << (all_faster ? "faster than the paper on every lattice\n"
                           : "SLOWER than the paper on some lattice\n")
            << (all_same
                    ? "SSA and the full re-solve pick the same top candidate on every lattice\n"
                    : "SSA and the full re-solve DIFFER on some lattice\n");
  return all_faster && all_same ? 0 : 1;
}
