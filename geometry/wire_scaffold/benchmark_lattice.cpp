// The benchmark lattices: nodes, rods, supports and loads.
#include "geometry/wire_scaffold/benchmark_lattice.hpp"

namespace zipfab::geometry::wire_scaffold {

FrameModel benchmark_lattice(int k, double spacing_mm, double top_load_N) {
  FrameModel model;
  auto index = [k](int x, int y, int z) { return x + k * (y + k * z); };
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x)
        model.nodes_mm.push_back({spacing_mm * x, spacing_mm * y, spacing_mm * z});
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
      model.loads.push_back({index(x, y, k - 1), {0, 0, -top_load_N}});
    }
  return model;
}

}  // namespace zipfab::geometry::wire_scaffold
