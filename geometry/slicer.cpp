#include "geometry/slicer.hpp"

#include <fmt/format.h>

#include "geometry/layer_plan.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_slicer.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/path_order.hpp"
#include "geometry/path_simplifier.hpp"
#include "geometry/toolpath_generator.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

using profiles::Region;

LayerStack Slicer::slice(const TriangleMesh& mesh, const profiles::Settings& settings,
                         bool embed_mesh) {
  const std::string name = mesh.source().empty() ? std::string("mesh") : mesh.source();
  const MeshTopology topology(mesh);
  const BuildVolume volume = BuildVolume::from(settings);
  MeshCheck::check(mesh, topology, volume);

  // Placement: the translation is applied while cutting, the mesh itself is not copied.
  const BoundingBox3 box = mesh.bounding_box();
  double dx = 0, dy = 0;
  if (settings.get(profiles::key::center_part)) {
    dx = volume.bed_width / 2 - (box.min_x + box.max_x) / 2;
    dy = volume.bed_depth / 2 - (box.min_y + box.max_y) / 2;
  }
  LayerStack stack;
  stack.part_box = {box.min_x + dx, box.min_y + dy, 0,
                    box.max_x + dx, box.max_y + dy, box.max_z - box.min_z};
  const auto& pb = stack.part_box;
  constexpr double slack = 1e-6;
  if (pb.min_x < volume.bed_margin - slack || pb.min_y < volume.bed_margin - slack ||
      pb.max_x > volume.bed_width - volume.bed_margin + slack ||
      pb.max_y > volume.bed_depth - volume.bed_margin + slack)
    throw MeshError(
        fmt::format("{}: part outside the bed: it spans X {:.2f} … {:.2f}, Y {:.2f} … {:.2f} mm, "
                    "the usable bed is "
                    "X {:g} … {:g}, Y {:g} … {:g} mm (set center_part: true to centre it)",
                    name, pb.min_x, pb.max_x, pb.min_y, pb.max_y, volume.bed_margin,
                    volume.bed_width - volume.bed_margin, volume.bed_margin,
                    volume.bed_depth - volume.bed_margin));

  LayerPlan plan;
  try {
    plan = LayerPlan::make(pb.max_z, LayerPlanParams::from(settings, embed_mesh));
  } catch (const InputError& error) {  // too thin: name the file
    throw MeshError(fmt::format("{}: {}", name, error.what()));
  }
  const auto& planned = plan.layers();
  const std::size_t n = planned.size();

  // Cut every printed layer in one sweep over the mesh.
  std::vector<double> heights;
  std::vector<std::size_t> cut_layers;
  for (const auto& layer : planned) {
    if (layer.region == Region::placeholder) continue;
    heights.push_back(box.min_z + layer.cut_z);
    cut_layers.push_back(static_cast<std::size_t>(layer.index));
  }
  std::vector<std::vector<Island>> islands(n);
  {
    auto cuts = MeshSlicer(mesh, topology).slice(heights, dx, dy);
    // Simplified once here, so that every offset and clip below, and the walls, work on it.
    const PathSimplifier simplifier(settings.get(profiles::key::path_resolution_mm),
                                    settings.get(profiles::key::path_deviation_mm));
    for (std::size_t i = 0; i < cut_layers.size(); ++i) {
      simplifier.simplify(cuts[i]);
      islands[cut_layers[i]] = std::move(cuts[i]);
    }
  }
  std::vector<ClipperLib::Paths> outlines(n);
  for (std::size_t i = 0; i < n; ++i) outlines[i] = flatten(islands[i]);

  const ToolpathGenerator generator(ToolpathParams::from(settings));
  const auto& rules = settings.region_rules();
  profiles::RuleContext context;
  context.wall_count = static_cast<int>(settings.get(profiles::key::wall_count));
  context.mesh_thickness = settings.get(profiles::key::mesh_thickness);
  context.mesh_bond_factor = settings.get(profiles::key::mesh_bond_factor);
  const int top_layers = static_cast<int>(settings.get(profiles::key::top_layers));
  const int bottom_layers = static_cast<int>(settings.get(profiles::key::bottom_layers));

  Point2 nozzle{0, 0};
  stack.layers.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PlannedLayer& layer = planned[i];
    LayerToolpaths out;
    out.index = layer.index;
    out.z = layer.z;
    out.height = layer.height;
    out.region = layer.region;
    out.region_layer = layer.region_layer;
    context.layer_height = layer.height;
    const profiles::LayerRule rule = rules.resolve(layer.region, layer.region_layer, context);
    if (layer.region != Region::placeholder && rule.extrude && !islands[i].empty()) {
      // Solid where any of the layers within top_layers above or bottom_layers below is
      // missing there; the placeholder and beyond the part count as empty.
      std::vector<const ClipperLib::Paths*> neighbours;
      const auto index = static_cast<int>(i);
      for (int j = index - bottom_layers; j <= index + top_layers; ++j) {
        if (j == index) continue;
        const bool usable =
            j >= 0 && j < static_cast<int>(n) && planned[j].region != Region::placeholder;
        neighbours.push_back(usable ? &outlines[j] : nullptr);
      }
      const ClipperLib::Paths supported =
          neighbours.empty() ? outlines[i] : ToolpathGenerator::intersect_all(neighbours);
      out.paths =
          PathOrder::order(generator.generate(islands[i], supported, rule, layer.index), nozzle);
    }
    stack.layers.push_back(std::move(out));
  }

  if (plan.pause_after()) {
    const int after = *plan.pause_after();
    stack.mesh_pause = PausePoint{after, planned[after].z, "mesh"};
    const PlannedLayer& first_upper = planned[after + 2];
    stack.bonding_flow =
        (1 + context.mesh_thickness / first_upper.height) * context.mesh_bond_factor;
  }
  return stack;
}

}  // namespace zipfab::geometry
