// AssemblyOrder: a breadth-first spanning tree from the ground, then the rods that close loops.
#include "geometry/wire_scaffold/assembly_order.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <deque>
#include <set>

#include "core/input_error.hpp"

namespace zipfab::geometry::wire_scaffold {

std::size_t AssemblyOrder::loop_rods() const {
  return static_cast<std::size_t>(std::count_if(
      moves.begin(), moves.end(), [](const AssemblyMove& m) { return m.closes_loop; }));
}

namespace {

struct Neighbour {
  int node = 0;
  int rod = 0;
};

std::vector<std::vector<Neighbour>> neighbours_of(const FrameModel& model,
                                                  const std::set<int>& ground) {
  std::vector<std::vector<Neighbour>> neighbours(model.nodes_mm.size());
  for (std::size_t r = 0; r < model.rods.size(); ++r) {
    const auto [a, b] = model.rods[r];
    neighbours[static_cast<std::size_t>(a)].push_back({b, static_cast<int>(r)});
    neighbours[static_cast<std::size_t>(b)].push_back({a, static_cast<int>(r)});
  }
  // Ground first, then by node number: the base goes together before anything stands on it.
  for (auto& list : neighbours)
    std::sort(list.begin(), list.end(), [&](const Neighbour& p, const Neighbour& q) {
      const bool p_ground = ground.contains(p.node), q_ground = ground.contains(q.node);
      return p_ground != q_ground ? p_ground : p.node < q.node;
    });
  return neighbours;
}

}  // namespace

AssemblyOrder assembly_order(const FrameModel& model, const std::string& where) {
  if (model.supports.empty())
    throw InputError(fmt::format("{}: the scaffold has no ground node to build from", where));
  std::set<int> ground;
  for (const auto& [node, support] : model.supports) ground.insert(node);
  const auto neighbours = neighbours_of(model, ground);
  AssemblyOrder order;
  order.first_node = *ground.begin();
  std::vector<int> depth(model.nodes_mm.size(), -1);
  std::vector<bool> rod_used(model.rods.size(), false);
  depth[static_cast<std::size_t>(order.first_node)] = 0;
  std::deque<int> queue{order.first_node};
  while (!queue.empty()) {
    const int node = queue.front();
    queue.pop_front();
    for (const Neighbour& next : neighbours[static_cast<std::size_t>(node)]) {
      if (depth[static_cast<std::size_t>(next.node)] >= 0) continue;
      depth[static_cast<std::size_t>(next.node)] = depth[static_cast<std::size_t>(node)] + 1;
      rod_used[static_cast<std::size_t>(next.rod)] = true;
      order.moves.push_back(
          {next.rod, node, next.node, depth[static_cast<std::size_t>(next.node)], false});
      queue.push_back(next.node);
    }
  }
  for (std::size_t n = 0; n < depth.size(); ++n)
    if (depth[n] < 0)
      throw InputError(
          fmt::format("{}: node {} is not connected to the ground (node {}) by any rod", where, n,
                      order.first_node));
  std::vector<AssemblyMove> loops;
  for (std::size_t r = 0; r < model.rods.size(); ++r) {
    if (rod_used[r]) continue;
    auto [a, b] = model.rods[r];
    if (depth[static_cast<std::size_t>(a)] > depth[static_cast<std::size_t>(b)]) std::swap(a, b);
    loops.push_back({static_cast<int>(r), a, b, depth[static_cast<std::size_t>(b)], true});
  }
  std::stable_sort(loops.begin(), loops.end(),
                   [](const AssemblyMove& p, const AssemblyMove& q) { return p.depth < q.depth; });
  order.moves.insert(order.moves.end(), loops.begin(), loops.end());
  return order;
}

AssemblySteps assembly_steps(const AssemblyOrder& order, const FrameModel& model,
                             const std::vector<double>& cut_length_mm, const std::string& title,
                             const std::string& figure) {
  AssemblySteps steps(
      title,
      fmt::format("{} rods and {} connectors. Start with connector {} on the ground; every step "
                  "presses one rod into two connectors up to their stops. The last {} rods close "
                  "loops: flex the frame a little to get each one in.",
                  model.rods.size(), model.nodes_mm.size(), order.first_node, order.loop_rods()));
  for (const AssemblyMove& move : order.moves) {
    const auto rod = static_cast<std::size_t>(move.rod);
    const std::string cut = rod < cut_length_mm.size()
                                ? fmt::format(" (cut to {:.1f} mm)", cut_length_mm[rod])
                                : std::string();
    AssemblyStep step;
    step.parts = {fmt::format("rod {}", move.rod), fmt::format("connector {}", move.to_node)};
    if (move.closes_loop) {
      step.text = fmt::format(
          "**Closes a loop:** rod {}{} between connectors {} and {}, both in "
          "place: flex the frame to seat it.",
          move.rod, cut, move.from_node, move.to_node);
      step.parts.push_back(fmt::format("connector {}", move.from_node));
    } else {
      step.text = fmt::format("Rod {}{} into connector {}, then connector {} onto its other end.",
                              move.rod, cut, move.from_node, move.to_node);
    }
    if (steps.steps().empty() && !figure.empty()) {
      step.figure = figure;
      step.caption = "the scaffold from three sides, every connector numbered";
    }
    steps.add(std::move(step));
  }
  return steps;
}

}  // namespace zipfab::geometry::wire_scaffold
