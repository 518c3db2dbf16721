#include "geometry/wire_scaffold/rod_buckling.hpp"

#include <algorithm>
#include <numbers>

#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

std::vector<RodBuckling> RodBuckling::of(const FrameModel& model, const FrameSolution& solution) {
  std::vector<RodBuckling> out;
  const double EI = model.section.E_MPa * model.section.I_mm4();  // N·mm²
  for (std::size_t r = 0; r < model.rods.size(); ++r) {
    const auto [a, b] = model.rods[r];
    const double length_mm = norm(model.nodes_mm[b] - model.nodes_mm[a]);
    RodBuckling rod;
    rod.rod = static_cast<int>(r);
    rod.critical_N = std::numbers::pi * std::numbers::pi * EI / (length_mm * length_mm);
    if (r < solution.rod_end_forces.size())
      rod.compression_N = std::max(0.0, -solution.rod_end_forces[r].tension_N());
    out.push_back(rod);
  }
  return out;
}

}  // namespace zipfab::geometry::wire_scaffold
