// SubsectionAnalysis: cut out the candidate's neighbourhood, hold its rim, solve the cut.
#include "geometry/wire_scaffold/subsection_analysis.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace zipfab::geometry::wire_scaffold {

namespace {

// Every node's stress in the candidate as the cut estimates it: the cut's nodes from the cut,
// a rim node also from its rods outside the cut (unchanged: both their ends are held where they
// were), every other node from the full solution.
double estimated_average(const FrameModel& candidate, const FrameSolution& full,
                         const FrameSolution& cut, const std::map<int, int>& to_cut,
                         const std::set<int>& inner) {
  std::vector<double> stress(candidate.nodes_mm.size(), 0);
  for (std::size_t n = 0; n < full.node_stress_MPa.size(); ++n)
    if (!to_cut.contains(static_cast<int>(n))) stress[n] = full.node_stress_MPa[n];
  for (const auto& [node, index] : to_cut)
    stress[static_cast<std::size_t>(node)] = cut.node_stress_MPa[static_cast<std::size_t>(index)];
  // Old rods keep their numbers; those that touch no inner node are outside the cut.
  for (std::size_t r = 0; r < full.rod_end_stress_MPa.size(); ++r) {
    const auto [a, b] = candidate.rods[r];
    if (inner.contains(a) || inner.contains(b)) continue;
    for (const auto& [end, node] : {std::pair{0, a}, std::pair{1, b}})
      if (to_cut.contains(node))
        stress[static_cast<std::size_t>(node)] =
            std::max(stress[static_cast<std::size_t>(node)], full.rod_end_stress_MPa[r][end]);
  }
  double sum = 0;
  for (double value : stress) sum += value;
  return stress.empty() ? 0 : sum / static_cast<double>(stress.size());
}

}  // namespace

SubsectionResult SubsectionAnalysis::analyse(const Candidate& candidate,
                                             const FrameSolution& solution,
                                             const std::string& where) {
  const FrameModel& full = candidate.model;
  std::set<int> inner{candidate.i, candidate.j, candidate.k};
  inner.insert(candidate.new_nodes.begin(), candidate.new_nodes.end());

  // Every rod with an end among the inner nodes, and the nodes they reach.
  FrameModel cut;
  cut.section = full.section;
  std::map<int, int> to_cut;  // candidate node -> cut node
  auto cut_node = [&](int node) {
    auto [it, added] = to_cut.try_emplace(node, static_cast<int>(cut.nodes_mm.size()));
    if (added) cut.nodes_mm.push_back(full.nodes_mm[static_cast<std::size_t>(node)]);
    return it->second;
  };
  for (int node : inner) cut_node(node);
  for (const auto& [a, b] : full.rods)
    if (inner.contains(a) || inner.contains(b)) cut.rods.emplace_back(cut_node(a), cut_node(b));

  SubsectionResult result;
  result.inner_nodes.assign(inner.begin(), inner.end());
  for (const auto& [node, index] : to_cut) {
    if (inner.contains(node)) continue;
    result.boundary_nodes.push_back(node);
    // The rim stays where the full solve put it (a new node is never on the rim: new nodes are
    // inner, and old nodes keep their solution).
    cut.prescribed.push_back({index, solution.displacement[static_cast<std::size_t>(node)]});
  }
  for (const auto& [node, support] : full.supports)
    if (inner.contains(node)) cut.supports.emplace_back(to_cut.at(node), support);
  for (const PointLoad& load : full.loads)
    if (inner.contains(load.node)) cut.loads.push_back({to_cut.at(load.node), load.force_N});

  const FrameSolution local = FrameSolver::solve(cut, where);
  result.rods = cut.rods.size();
  result.dof_count = local.dof_count;
  for (int node : result.inner_nodes) {
    const double stress = local.node_stress_MPa[static_cast<std::size_t>(to_cut.at(node))];
    result.average_stress_MPa += stress / static_cast<double>(result.inner_nodes.size());
    result.max_stress_MPa = std::max(result.max_stress_MPa, stress);
  }
  result.estimated_average_stress_MPa = estimated_average(full, solution, local, to_cut, inner);
  return result;
}

}  // namespace zipfab::geometry::wire_scaffold
