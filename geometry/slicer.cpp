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

namespace {

struct Placement {
  double dx = 0, dy = 0;  // mm, applied while cutting: the mesh itself is not copied
  BoundingBox3 part_box;
};

// Where the part goes on the bed (centred when center_part); outside the usable bed is refused.
Placement place(const TriangleMesh& mesh, const profiles::Settings& settings,
                const BuildVolume& volume, const std::string& name) {
  const BoundingBox3 box = mesh.bounding_box();
  Placement at;
  if (settings.get(profiles::key::center_part)) {
    at.dx = volume.bed_width / 2 - (box.min_x + box.max_x) / 2;
    at.dy = volume.bed_depth / 2 - (box.min_y + box.max_y) / 2;
  }
  at.part_box = {box.min_x + at.dx, box.min_y + at.dy, 0,
                 box.max_x + at.dx, box.max_y + at.dy, box.max_z - box.min_z};
  const auto& pb = at.part_box;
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
  return at;
}

// Every printed layer's islands, cut in one sweep over the mesh and simplified once here, so
// that every offset and clip below, and the walls, work on them; placeholders stay empty.
std::vector<std::vector<Island>> cut_layers(const TriangleMesh& mesh, const MeshTopology& topology,
                                            const std::vector<PlannedLayer>& planned,
                                            const Placement& at,
                                            const profiles::Settings& settings) {
  const double min_z = mesh.bounding_box().min_z;
  std::vector<double> heights;
  std::vector<std::size_t> printed;
  for (const auto& layer : planned) {
    if (layer.region == Region::placeholder) continue;
    heights.push_back(min_z + layer.cut_z);
    printed.push_back(static_cast<std::size_t>(layer.index));
  }
  std::vector<std::vector<Island>> islands(planned.size());
  auto cuts = MeshSlicer(mesh, topology).slice(heights, at.dx, at.dy);
  const PathSimplifier simplifier(settings.get(profiles::key::path_resolution_mm),
                                  settings.get(profiles::key::path_deviation_mm));
  for (std::size_t i = 0; i < printed.size(); ++i) {
    simplifier.simplify(cuts[i]);
    islands[printed[i]] = std::move(cuts[i]);
  }
  return islands;
}

// Where layer i is supported: inside every layer within top_layers above and bottom_layers
// below it (solid elsewhere); the placeholder and beyond the part count as empty.
ClipperLib::Paths supported_area(std::size_t i, const std::vector<PlannedLayer>& planned,
                                 const std::vector<ClipperLib::Paths>& outlines, int top_layers,
                                 int bottom_layers) {
  std::vector<const ClipperLib::Paths*> neighbours;
  const auto index = static_cast<int>(i);
  const auto n = static_cast<int>(planned.size());
  for (int j = index - bottom_layers; j <= index + top_layers; ++j) {
    if (j == index) continue;
    const bool usable = j >= 0 && j < n && planned[j].region != Region::placeholder;
    neighbours.push_back(usable ? &outlines[j] : nullptr);
  }
  return neighbours.empty() ? outlines[i] : ToolpathGenerator::intersect_all(neighbours);
}

}  // namespace

LayerStack Slicer::slice(const TriangleMesh& mesh, const profiles::Settings& settings,
                         bool embed_mesh) {
  const std::string name = mesh.source().empty() ? std::string("mesh") : mesh.source();
  const MeshTopology topology(mesh);
  const BuildVolume volume = BuildVolume::from(settings);
  MeshCheck::check(mesh, topology, volume);
  const Placement at = place(mesh, settings, volume, name);
  LayerStack stack;
  stack.part_box = at.part_box;

  LayerPlan plan;
  try {
    plan = LayerPlan::make(at.part_box.max_z, LayerPlanParams::from(settings, embed_mesh));
  } catch (const InputError& error) {  // too thin: name the file
    throw MeshError(fmt::format("{}: {}", name, error.what()));
  }
  const auto& planned = plan.layers();
  const std::size_t n = planned.size();
  const auto islands = cut_layers(mesh, topology, planned, at, settings);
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
      const auto supported = supported_area(i, planned, outlines, top_layers, bottom_layers);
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
