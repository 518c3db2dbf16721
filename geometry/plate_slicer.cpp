#include "geometry/plate_slicer.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "geometry/mesh_check.hpp"
#include "geometry/slicer.hpp"

namespace zipfab::geometry {

LayerStack PlateSlicer::slice(const std::vector<TriangleMesh>& parts,
                              const profiles::Settings& settings) {
  const bool embed = settings.get(profiles::key::mesh_embed);
  LayerStack merged;
  bool first = true;
  for (const auto& mesh : parts) {
    LayerStack stack = Slicer::slice(mesh, settings, embed);
    if (first) {
      merged = std::move(stack);
      first = false;
      continue;
    }
    if (stack.layers.size() != merged.layers.size())
      throw MeshError(fmt::format("{} has {} layers, the plate {}", mesh.source(),
                                  stack.layers.size(), merged.layers.size()));
    for (std::size_t k = 0; k < stack.layers.size(); ++k) {
      auto& to = merged.layers[k].paths;
      auto& from = stack.layers[k].paths;
      to.insert(to.end(), std::make_move_iterator(from.begin()),
                std::make_move_iterator(from.end()));
    }
    auto& box = merged.part_box;
    const auto& b = stack.part_box;
    box.min_x = std::min(box.min_x, b.min_x), box.min_y = std::min(box.min_y, b.min_y);
    box.max_x = std::max(box.max_x, b.max_x), box.max_y = std::max(box.max_y, b.max_y);
    box.max_z = std::max(box.max_z, b.max_z);
  }
  return merged;
}

}  // namespace zipfab::geometry
