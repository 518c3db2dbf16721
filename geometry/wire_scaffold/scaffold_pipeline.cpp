#include "geometry/wire_scaffold/scaffold_pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "geometry/bed_fit.hpp"
#include "geometry/cgal/connector_builder.hpp"
#include "geometry/layout_svg.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/wire_scaffold/assembly_order.hpp"
#include "geometry/wire_scaffold/cut_list.hpp"
#include "geometry/wire_scaffold/fea_report.hpp"
#include "geometry/wire_scaffold/rod_buckling.hpp"
#include "geometry/wire_scaffold/rod_labels.hpp"
#include "geometry/wire_scaffold/scaffold_svg.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kConnectorGap_mm = 6;  // between two connectors' footprints on a plate

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

TriangleMesh scaled(const TriangleMesh& mesh, double scale) {
  if (scale == 1) return mesh;
  TriangleMesh out(mesh.source());
  out.reserve(mesh.vertex_count(), mesh.triangle_count());
  for (const auto& v : mesh.vertices()) out.add_vertex({v.x * scale, v.y * scale, v.z * scale});
  for (const auto& t : mesh.triangles()) out.add_triangle(t[0], t[1], t[2]);
  return out;
}

// The part turned and moved in XY by a placement (a turn about Z keeps it outward facing).
TriangleMesh placed(const TriangleMesh& part, const Rigid2& transform, std::string name) {
  TriangleMesh out(std::move(name));
  out.reserve(part.vertex_count(), part.triangle_count());
  for (const auto& v : part.vertices()) {
    const Point2 p = transform.apply({v.x, v.y});
    out.add_vertex({p.x, p.y, v.z});
  }
  for (const auto& t : part.triangles()) out.add_triangle(t[0], t[1], t[2]);
  return out;
}

// A connector's footprint: the convex hull of its vertices seen from above.
Polygon2 footprint(const TriangleMesh& mesh) {
  std::vector<Point2> points;
  points.reserve(mesh.vertex_count());
  for (const auto& v : mesh.vertices()) points.push_back({v.x, v.y});
  return BedFit::convex_hull(std::move(points));
}

// The rod nearest to buckling (the largest compression over critical load), or none.
std::optional<RodBuckling> worst_buckling(const std::vector<RodBuckling>& rods) {
  std::optional<RodBuckling> worst;
  for (const auto& rod : rods)
    if (!worst || rod.ratio() > worst->ratio()) worst = rod;
  return worst;
}

}  // namespace

ScaffoldPipeline::ScaffoldPipeline(const DesignHeader& header, ScaffoldDesign design,
                                   const profiles::Settings& settings,
                                   const profiles::ProfileLoader& loader)
    : header_(header), design_(std::move(design)) {
  // Every stage's InputError becomes a DesignError, so that `zipfab design` exits 2 on it.
  try {
    run(settings, loader);
  } catch (const DesignError&) {
    throw;
  } catch (const InputError& error) {
    throw DesignError(error.what());
  }
}

void ScaffoldPipeline::run(const profiles::Settings& settings,
                           const profiles::ProfileLoader& loader) {
  auto start = Clock::now();
  try {
    rod_ = profiles::RodMaterial::find(loader, design_.rod_material);
  } catch (const InputError& error) {
    throw DesignError(fmt::format("{}: rods.material: {}", where(), error.what()));
  }
  initial_ = graph(settings);
  if (repair_) timings_.push_back({"mesh repair", repair_->seconds});
  initial_.section = {design_.rod_diameter_mm, rod_.E_MPa, rod_.G_MPa};
  apply_supports_and_loads(design_, initial_);
  timings_.push_back({"scaffold", seconds_since(start)});

  start = Clock::now();
  // The analysis fails on a mechanism (too few supports): the ground selection is at fault.
  report_ = refine(initial_, rod_.yield_MPa, design_.rules, design_.max_iterations,
                   design_.ground.where, design_.rank, design_.named);
  buckling_ = RodBuckling::of(report_.model, report_.solution);
  timings_.push_back({"analysis", seconds_since(start)});

  start = Clock::now();
  specs_ = connector_specs(report_.model, design_.fit_clearance_mm, design_.rules.min_angle_deg,
                           where());
  cut_lengths_mm_ = CutList::cut_lengths_mm(report_.model, specs_, where());
  print_settings_ = connector_settings(settings);
  if (design_.coupon)
    coupon_ = ClearanceCoupon::for_rod(design_.rod_diameter_mm);
  else
    build_connectors();
  timings_.push_back({"connectors", seconds_since(start)});

  start = Clock::now();
  pack(settings);
  timings_.push_back({"plates", seconds_since(start)});
}

// No mesh pause, at least 3 walls round each bore, and solid unless the design's own overrides
// (`set:`, --set) give an infill.
profiles::Settings ScaffoldPipeline::connector_settings(const profiles::Settings& settings) {
  namespace key = profiles::key;
  profiles::Settings out = settings;
  out.set(key::mesh_embed.name, false, "wire_scaffold: connectors embed nothing");
  out.set(key::wall_count.name, std::max<std::int64_t>(3, settings.get(key::wall_count)),
          "wire_scaffold: at least 3 walls round each bore");
  if (settings.entry(key::infill_density.name).origin.rfind("--set", 0) != 0)
    out.set(key::infill_density.name, 100.0, "wire_scaffold: solid connectors");
  return out;
}

FrameModel ScaffoldPipeline::graph(const profiles::Settings& settings) {
  if (design_.mode == ScaffoldMode::explicit_graph)
    return scaffold_explicit(design_.nodes_mm, design_.edges, design_.rules,
                             where() + ": scaffold.explicit");
  std::filesystem::path file = design_.mesh_file;
  if (file.is_relative()) file = header_.base_dir / file;
  const std::string at = design_.mesh_line > 0
                             ? fmt::format("{}:{}: input.mesh", where(), design_.mesh_line)
                             : where() + ": input.mesh";
  try {
    auto repaired = MeshRepair::load(file.string(), RepairOptions::from(settings));
    repair_ = repaired.report;
    const TriangleMesh mesh = scaled(repaired.mesh, design_.mesh_scale);
    if (design_.mode == ScaffoldMode::simplified)
      return scaffold_auto(mesh, design_.target_vertices, design_.rules);
    return scaffold_sections(mesh, design_.sections, design_.reference_x, design_.rules);
  } catch (const InputError& error) {
    // The mesh's own messages name the mesh file; the design line says which design used it.
    throw DesignError(fmt::format("{}: {}", at, error.what()));
  }
}

void ScaffoldPipeline::build_connectors() {
  ConnectorBuildOptions options;
  options.emboss = design_.emboss;
  for (const auto& spec : specs_) {
    TriangleMesh part = oriented_for_print(build_connector(spec, options), spec);
    part.set_source(fmt::format("connector {}", spec.node));
    connectors_.push_back(std::move(part));
  }
}

void ScaffoldPipeline::pack(const profiles::Settings& settings) {
  volume_ = BuildVolume::from(settings);
  const BuildVolume& volume = volume_;
  const auto too_tall = [&](double height, const std::string& what) {
    if (height > volume.max_height)
      throw DesignError(fmt::format("{}: {} is {:.1f} mm tall, above the printer's {:g} mm",
                                    where(), what, height, volume.max_height));
  };
  for (std::size_t k = 0; k < connectors_.size(); ++k) {
    const auto& part = connectors_[k];
    too_tall(part.bounding_box().max_z, part.source());
    PlateItem item;  // no item label: the number inside the outline says it, as the hub does
    item.pieces.push_back({{footprint(part)}, {0, 0}, std::to_string(specs_[k].node)});
    items_.push_back(std::move(item));
    item_nodes_.push_back(specs_[k].node);
  }
  if (coupon_) {
    too_tall(coupon_->height_mm, "the clearance coupon");
    items_.push_back(coupon_->item());
    item_nodes_.push_back(-1);
  }
  plates_ = PlatePacker::pack(items_, {volume.usable_width(), volume.usable_depth()},
                              volume.bed_margin, kConnectorGap_mm);
}

std::vector<TriangleMesh> ScaffoldPipeline::plate_parts(const Plate& plate) const {
  std::vector<TriangleMesh> parts;
  const std::string stem = "plate-" + std::to_string(plate.number);
  for (const auto& placement : plate.placements) {
    const int node = item_nodes_[placement.item];
    if (node < 0)
      parts.push_back(placed(coupon_->mesh("coupon"), placement.transform, stem + " coupon"));
    else
      parts.push_back(placed(connectors_[placement.item], placement.transform,
                             fmt::format("{} connector {}", stem, node)));
  }
  return parts;
}

std::string ScaffoldPipeline::layout_svg() const {
  const LayoutText text{
      header_.name,
      coupon_ ? std::string("the clearance coupon")
              : fmt::format("{} connectors", connectors_.size()),
      coupon_ ? "bores +0.00 to +0.30 mm left to right; bore k has k notches in the front edge"
              : "each outline: a connector seen from above, numbered by its node (embossed on "
                "the hub)"};
  return LayoutSvg::render(text, plates_, items_,
                           {volume_.bed_width, volume_.bed_depth, volume_.bed_margin});
}

std::string ScaffoldPipeline::scaffold_svg() const {
  return ScaffoldSvg::render(header_.name, report_.model, report_.solution, rod_.yield_MPa);
}

std::string ScaffoldPipeline::assembly_md() const {
  const auto order = assembly_order(report_.model, where());
  return assembly_steps(order, report_.model, cut_lengths_mm_, header_.name, "scaffold.svg")
      .render();
}

std::string ScaffoldPipeline::cut_list_csv() const {
  return CutList::of(report_.model, specs_, where()).render();
}

nlohmann::json ScaffoldPipeline::fea_report() const {
  nlohmann::json report = FeaReport::of(report_, rod_.yield_MPa);
  nlohmann::json buckling = nlohmann::json::array();
  for (const auto& rod : buckling_)
    buckling.push_back({{"rod", rod.rod},
                        {"compression_N", rod.compression_N},
                        {"critical_N", rod.critical_N},
                        {"ratio", rod.ratio()}});
  report["buckling"] = {{"method", "Euler, each rod pinned at both ends (K = 1)"},
                        {"rods", buckling}};
  return report;
}

std::string ScaffoldPipeline::labels_svg() const {
  return RodLabels::render(header_.name, report_.model, cut_lengths_mm_);
}

nlohmann::json ScaffoldPipeline::manifest() const {
  using nlohmann::json;
  const FrameModel& m = report_.model;
  const auto worst = worst_buckling(buckling_);
  json connectors = json::array();
  for (const auto& spec : specs_)
    connectors.push_back({{"node", spec.node},
                          {"rods", spec.rods},
                          {"stop_radius_mm", spec.stop_radius_mm},
                          {"hub_radius_mm", spec.hub_radius_mm()},
                          {"bore_mm", spec.bore_mm},
                          {"socket_depth_mm", spec.socket_depth_mm},
                          {"min_angle_deg", spec.min_angle_deg}});
  json out = {
      {"rods",
       {{"count", m.rods.size()},
        {"diameter_mm", m.section.diameter_mm},
        {"material", rod_.name},
        {"yield_MPa", rod_.yield_MPa},
        {"cut_total_mm", std::accumulate(cut_lengths_mm_.begin(), cut_lengths_mm_.end(), 0.0)}}},
      {"nodes", m.nodes_mm.size()},
      {"initial", {{"nodes", initial_.nodes_mm.size()}, {"rods", initial_.rods.size()}}},
      {"refinement",
       {{"steps", report_.steps.size()},
        {"stop", to_string(report_.stop)},
        {"max_stress_before_MPa", report_.max_stress_before_MPa},
        {"max_stress_after_MPa", report_.max_stress_after_MPa},
        {"below_yield", report_.max_stress_after_MPa <= rod_.yield_MPa}}},
      {"max_displacement_mm", report_.solution.max_displacement_mm},
      {"max_buckling_ratio", worst ? worst->ratio() : 0.0},
      {"fit_clearance_mm", design_.fit_clearance_mm},
      {"connectors", connectors}};
  if (coupon_)
    out["coupon"] = {{"clearances_mm", coupon_->clearances_mm},
                     {"bore_x_mm", coupon_->bore_x_mm},
                     {"height_mm", coupon_->height_mm}};
  if (repair_) {
    out["mesh_repair"] = repair_->to_json();
    out["mesh_repair"].erase("seconds");  // in the timings: the manifest is the same every run
  }
  return out;
}

nlohmann::json ScaffoldPipeline::plate_manifest(const Plate& plate) const {
  nlohmann::json nodes = nlohmann::json::array();
  bool coupon = false;
  for (const auto& placement : plate.placements) {
    const int node = item_nodes_[placement.item];
    if (node < 0)
      coupon = true;
    else
      nodes.push_back(node);
  }
  nlohmann::json out = {{"connectors", nodes}};
  if (coupon) out["coupon"] = true;
  return out;
}

std::string ScaffoldPipeline::summary() const {
  const FrameModel& m = report_.model;
  std::string out = fmt::format(
      "{}: wire scaffold of {} nodes and {} rods (Ø {:g} mm {}), from {} nodes and {} rods\n",
      header_.name, m.nodes_mm.size(), m.rods.size(), m.section.diameter_mm, rod_.name,
      initial_.nodes_mm.size(), initial_.rods.size());
  out += fmt::format(
      "  stress {:.1f} MPa before, {:.1f} MPa after {} refinement step{} (yield {:g} MPa): {}\n",
      report_.max_stress_before_MPa, report_.max_stress_after_MPa, report_.steps.size(),
      report_.steps.size() == 1 ? "" : "s", rod_.yield_MPa, to_string(report_.stop));
  if (report_.max_stress_after_MPa > rod_.yield_MPa)
    out += "  WARNING: the scaffold stays above yield; see fea-report.json\n";
  if (const auto worst = worst_buckling(buckling_); worst && worst->compression_N > 0)
    out += fmt::format(
        "  {}rod {} carries {:.0f} N in compression, {:.0f} % of its Euler buckling "
        "load {:.0f} N\n",
        worst->ratio() >= 1 ? "WARNING: buckles: " : "", worst->rod, worst->compression_N,
        100 * worst->ratio(), worst->critical_N);
  const double total = std::accumulate(cut_lengths_mm_.begin(), cut_lengths_mm_.end(), 0.0);
  out += fmt::format("  rods to cut: {}, {:.0f} mm in all (cutlist.csv)\n", m.rods.size(), total);
  if (coupon_)
    out +=
        "  printing the clearance coupon instead of the connectors: bores +0.00 … +0.30 mm, "
        "left to right, bore k with k notches; set connectors.fit_clearance_mm to the tightest "
        "bore a rod slides into by hand\n";
  else
    out += fmt::format("  {} connectors on {} plate{} ({:.0f} × {:.0f} mm bed)\n",
                       connectors_.size(), plates_.size(), plates_.size() == 1 ? "" : "s",
                       volume_.bed_width, volume_.bed_depth);
  return out;
}

}  // namespace zipfab::geometry::wire_scaffold
