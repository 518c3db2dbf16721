#include "geometry/wire_scaffold/frame_model.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// Shorter than this a rod has no direction to build its local axes from.
constexpr double kMinRodLength_mm = 1e-6;

std::string node_range(std::size_t node_count) {
  if (node_count == 0) return "the scaffold has no nodes";
  return fmt::format("the scaffold has {} nodes (0..{})", node_count, node_count - 1);
}

bool has_node(int node, std::size_t node_count) {
  return node >= 0 && static_cast<std::size_t>(node) < node_count;
}

void check_positive(const std::string& where, const char* what, double value, const char* unit) {
  if (!(std::isfinite(value) && value > 0))
    throw InputError(
        fmt::format("{}: the rod {} must be positive, got {} {}", where, what, value, unit));
}

void check_rods(const FrameModel& model, const std::string& where) {
  const std::size_t node_count = model.nodes_mm.size();
  for (std::size_t i = 0; i < model.rods.size(); ++i) {
    const auto [a, b] = model.rods[i];
    if (!has_node(a, node_count) || !has_node(b, node_count))
      throw InputError(fmt::format("{}: rod {} joins node {} to node {}, but {}", where, i, a, b,
                                   node_range(node_count)));
    if (a == b) throw InputError(fmt::format("{}: rod {} joins node {} to itself", where, i, a));
    const Vec3& pa = model.nodes_mm[a];
    if (norm(model.nodes_mm[b] - pa) < kMinRodLength_mm)
      throw InputError(fmt::format(
          "{}: rod {} (node {} to node {}) has zero length: both nodes are at ({}, {}, {}) mm",
          where, i, a, b, pa.x, pa.y, pa.z));
  }
}

void check_supports_and_loads(const FrameModel& model, const std::string& where) {
  const std::size_t node_count = model.nodes_mm.size();
  if (model.supports.empty() && model.prescribed.empty())
    throw InputError(fmt::format(
        "{}: the scaffold has no supports (pin or fix at least one node, e.g. the ground nodes)",
        where));
  for (std::size_t i = 0; i < model.supports.size(); ++i) {
    const int node = model.supports[i].first;
    if (!has_node(node, node_count))
      throw InputError(fmt::format("{}: support {} is on node {}, but {}", where, i, node,
                                   node_range(node_count)));
  }
  for (std::size_t i = 0; i < model.prescribed.size(); ++i) {
    const int node = model.prescribed[i].node;
    if (!has_node(node, node_count))
      throw InputError(fmt::format("{}: prescribed node {} is node {}, but {}", where, i, node,
                                   node_range(node_count)));
    for (double value : model.prescribed[i].displacement)
      if (!std::isfinite(value))
        throw InputError(
            fmt::format("{}: prescribed node {} has a non-finite displacement", where, node));
    for (const auto& [supported, support] : model.supports)
      if (supported == node)
        throw InputError(fmt::format("{}: node {} is both supported and prescribed", where, node));
  }
  for (std::size_t i = 0; i < model.loads.size(); ++i) {
    const PointLoad& load = model.loads[i];
    if (!has_node(load.node, node_count))
      throw InputError(fmt::format("{}: load {} is on node {}, but {}", where, i, load.node,
                                   node_range(node_count)));
    if (!is_finite(load.force_N))
      throw InputError(
          fmt::format("{}: load {} (on node {}) has a non-finite force", where, i, load.node));
  }
}

}  // namespace

void FrameModel::validate(const std::string& where) const {
  check_positive(where, "diameter", section.diameter_mm, "mm");
  check_positive(where, "Young's modulus E", section.E_MPa, "MPa");
  check_positive(where, "shear modulus G", section.G_MPa, "MPa");
  for (std::size_t i = 0; i < nodes_mm.size(); ++i)
    if (!is_finite(nodes_mm[i]))
      throw InputError(fmt::format("{}: node {} has a non-finite position", where, i));
  check_rods(*this, where);
  check_supports_and_loads(*this, where);
}

}  // namespace zipfab::geometry::wire_scaffold
