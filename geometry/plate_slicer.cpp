#include "geometry/plate_slicer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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
    // With a mesh pause every part must pause at the same layer, so their heights must match.
    // Without one, parts of different heights share the layers they have in common (the same
    // layer plan puts them at the same Z) and the tallest goes on alone.
    if (embed && stack.layers.size() != merged.layers.size())
      throw MeshError(fmt::format("{} has {} layers, the plate {}", mesh.source(),
                                  stack.layers.size(), merged.layers.size()));
    for (std::size_t k = 0; k < stack.layers.size(); ++k) {
      if (k == merged.layers.size()) {
        merged.layers.push_back(std::move(stack.layers[k]));
        continue;
      }
      if (std::abs(stack.layers[k].z - merged.layers[k].z) > 1e-6)
        throw MeshError(fmt::format("{}: layer {} is at Z {} mm, the plate's at {} mm",
                                    mesh.source(), k, stack.layers[k].z, merged.layers[k].z));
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
