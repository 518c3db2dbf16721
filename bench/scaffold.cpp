// bench/scaffold: the wire_scaffold frame solve on the k×k×k lattices of Shape Structuralizer's
// Table 1 (k = 2..5: 8, 27, 64, 125 nodes), timed best of N against the paper's "without SSA"
// full solves; goal (spec 001 §6 check 9): faster than the paper on every lattice. Run by hand.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <vector>

#include "geometry/wire_scaffold/frame_solver.hpp"

using namespace zipfab::geometry;
using namespace zipfab::geometry::wire_scaffold;

namespace {

constexpr double kSpacing_mm = 100;
constexpr double kTopLoad_N = 10;  // on each top node, straight down
constexpr double kMinTiming_s = 0.5;
constexpr int kMinRuns = 5;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// k³ nodes 100 mm apart; rods between lattice neighbours and one diagonal in every unit face
// (so the frame is braced, not only held by its joints); the bottom layer pinned.
FrameModel lattice(int k) {
  FrameModel model;
  auto index = [k](int x, int y, int z) { return x + k * (y + k * z); };
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x)
        model.nodes_mm.push_back({kSpacing_mm * x, kSpacing_mm * y, kSpacing_mm * z});
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) {
        const int here = index(x, y, z);
        if (x + 1 < k) model.rods.push_back({here, index(x + 1, y, z)});
        if (y + 1 < k) model.rods.push_back({here, index(x, y + 1, z)});
        if (z + 1 < k) model.rods.push_back({here, index(x, y, z + 1)});
        if (x + 1 < k && y + 1 < k) model.rods.push_back({here, index(x + 1, y + 1, z)});
        if (x + 1 < k && z + 1 < k) model.rods.push_back({here, index(x + 1, y, z + 1)});
        if (y + 1 < k && z + 1 < k) model.rods.push_back({here, index(x, y + 1, z + 1)});
      }
  model.section = {8, 200000, 79300};  // steel, 8 mm
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      model.supports.push_back({index(x, y, 0), Support::pinned});
      model.loads.push_back({index(x, y, k - 1), {0, 0, -kTopLoad_N}});
    }
  return model;
}

// The best of at least kMinRuns solves and kMinTiming_s in all.
double best_solve_s(const FrameModel& model, FrameSolution& solution) {
  double best_s = 1e300, total_s = 0;
  for (int run = 0; run < kMinRuns || total_s < kMinTiming_s; ++run) {
    const auto start = std::chrono::steady_clock::now();
    solution = FrameSolver::solve(model, "bench/scaffold");
    const double run_s = seconds_since(start);
    best_s = std::min(best_s, run_s);
    total_s += run_s;
  }
  return best_s;
}

}  // namespace

int main() {
  // Table 1 of the paper, "without SSA" (hardware not stated).
  const double paper_s[] = {0.033, 0.421, 3.380, 10.610};
  std::cout << fmt::format("{:>5} {:>5} {:>9} {:>12} {:>10} {:>10} {:>9}\n", "nodes", "rods",
                           "size", "ours (s)", "paper (s)", "paper/us", "max u mm");
  bool all_faster = true;
  for (int k = 2; k <= 5; ++k) {
    const FrameModel model = lattice(k);
    FrameSolution solution;
    const double ours_s = best_solve_s(model, solution);
    const double paper = paper_s[k - 2];
    all_faster = all_faster && ours_s < paper;
    std::cout << fmt::format("{:>5} {:>5} {:>9} {:>12.3e} {:>10.3f} {:>10.0f} {:>9.5f}\n",
                             model.nodes_mm.size(), model.rods.size(),
                             solution.dof_count * solution.dof_count, ours_s, paper, paper / ours_s,
                             solution.max_displacement_mm);
  }
  std::cout << (all_faster ? "faster than the paper on every lattice\n"
                           : "SLOWER than the paper on some lattice\n");
  return all_faster ? 0 : 1;
}
