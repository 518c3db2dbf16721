#include "geometry/structcurve/design_pipeline.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "geometry/layout_svg.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/prism_builder.hpp"
#include "geometry/structcurve/tooth_clearance.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::geometry::structcurve {

namespace {

constexpr double deg = 180 / std::numbers::pi;

nlohmann::json vec(const Vec3& v) {
  return {v.x, v.y, v.z};
}
double round6(double x) {
  return std::round(x * 1e6) / 1e6;
}

}  // namespace

DesignPipeline::DesignPipeline(const DesignFile& file, const profiles::ProfileLoader& loader,
                               Options options)
    : DesignPipeline(file.header(), file.body<Design>(), file.settings(loader), options) {}

DesignPipeline::DesignPipeline(const DesignHeader& header, Design design,
                               const profiles::Settings& settings, Options options)
    : header_(header), design_(std::move(design)), options_(options), settings_(settings) {
  design_.validate();
  const BuildVolume volume = BuildVolume::from(settings_);
  bed_width_ = volume.bed_width;
  bed_depth_ = volume.bed_depth;
  margin_ = volume.bed_margin;
  bed_ = {volume.usable_width(), volume.usable_depth()};
  run();
}

void DesignPipeline::run() {
  using clock = std::chrono::steady_clock;
  auto mark = clock::now();
  auto lap = [&](const char* stage) {
    const auto now = clock::now();
    timings_.push_back({stage, std::chrono::duration<double>(now - mark).count()});
    mark = now;
  };
  auto located = [&](const DesignError& error) {
    const std::string what = error.what();
    return what.rfind(header_.source, 0) == 0
               ? error
               : DesignError(fmt::format("{}: {}", header_.source, what));
  };

  spline_ = std::make_unique<BezierSpline>(design_.control_points);
  frames_ = std::make_unique<CurveFrames>(*spline_, design_.theta_deg);
  lap("spline and frames");
  try {
    template_ = std::make_unique<ToothTemplate>(
        ToothTemplate::make(design_.template_name, design_.tooth, design_.tolerance));
  } catch (const DesignError& error) {
    throw located(error);
  }
  lap("template");
  if (options_.check_template) {
    check_ = TemplateCheck::run(*template_);
    if (!check_->ok())
      throw DesignError(fmt::format("{}: template: {} fails its check at these parameters:\n{}",
                                    header_.source, template_->name(), check_->summary()));
    lap("template check");
  }
  limits_ = CurvatureLimit::compute(*template_);
  lap("curvature limit");
  try {
    chain_ = std::make_unique<ToothChain>(ToothChain::lay_out(*template_, *frames_));
  } catch (const DesignError& error) {
    throw located(error);
  }
  chain_->check_curvature(limits_, design_);
  lap("chain");
  flat_ = std::make_unique<FlatChain>(ChainFlattening::flatten(*chain_));
  lap("flattening");
  ToothClearance::apply(*flat_, template_->tolerance());
  lap("clearance");
  // Segments as long as fit give diagonal strips, one per plate; shorter ones may share plates.
  // Try caps from the longest fit down to half of it and keep the fewest plates (then the
  // fewest segments).
  try {
    const int longest = ChainSegmenter::longest_fit(*flat_, bed_);
    bool first = true;
    for (int cap = longest; cap >= std::max(1, (longest + 1) / 2); --cap) {
      auto segments = ChainSegmenter::segment(*flat_, bed_, template_->tolerance(), cap);
      auto items = plate_items(segments);
      auto plates = PlatePacker::pack(items, bed_, margin_, options_.segment_gap);
      if (first || plates.size() < plates_.size() ||
          (plates.size() == plates_.size() && segments.size() < segments_.size())) {
        segments_ = std::move(segments);
        items_ = std::move(items);
        plates_ = std::move(plates);
        first = false;
      }
    }
  } catch (const DesignError& error) {
    throw located(error);
  }
  lap("segments");
  lap("plates");
}

static void add_tooth(TriangleMesh& mesh, const FlatTooth& tooth,
                      const std::vector<ToothSlab>& slabs, const Rigid2& move) {
  for (std::size_t k = 0; k < slabs.size(); ++k) {
    // 20 µm is far below what a 0.4 mm nozzle draws; finer arcs would only slow the slicer.
    const Polygons2 placed = poly::transformed(tooth.slabs[k], move);
    PrismBuilder::add_flat(mesh, poly::to_polygons(poly::simplified(poly::to_paths(placed), 0.02)),
                           slabs[k].w0, slabs[k].w1);
  }
}

std::vector<PlateItem> DesignPipeline::plate_items(const std::vector<Segment>& segments) const {
  const double p = template_->pitch();
  std::vector<PlateItem> items;
  items.reserve(segments.size());
  for (const auto& s : segments) {
    PlateItem item;
    for (int i : s.teeth) {
      const FlatTooth& tooth = flat_->teeth()[static_cast<std::size_t>(i)];
      // The number sits on the foot, over the mesh strip side of the tooth.
      const double v = (tooth.chain == 0 ? 1 : -1) *
                       (template_->mesh_band_inner() + template_->mesh_band_outer()) / 2;
      item.pieces.push_back(
          {tooth.footprint(), flat_->map({tooth.index * p + 0.5 * p, v}), std::to_string(i + 1)});
    }
    item.mesh_area = s.mesh_area;
    item.label = fmt::format("S{} · chain {} · teeth {}–{}", s.number, s.chain == 0 ? "A" : "B",
                             s.first() + 1, s.last() + 1);
    item.style = s.chain;
    items.push_back(std::move(item));
  }
  return items;
}

std::vector<TriangleMesh> DesignPipeline::plate_parts(const Plate& plate) const {
  std::vector<TriangleMesh> parts;
  for (const auto& placement : plate.placements)
    for (int i : segments_[placement.item].teeth) {
      TriangleMesh& mesh =
          parts.emplace_back(fmt::format("{} tooth {}", plate_stem(plate.number), i + 1));
      add_tooth(mesh, flat_->teeth()[i], template_->slabs(), placement.transform);
    }
  return parts;
}

TriangleMesh DesignPipeline::assembled_mesh() const {
  return chain_->assembled_mesh(true);
}

std::string DesignPipeline::layout_svg() const {
  const LayoutText text{
      header_.name, fmt::format("{} segments", segments_.size()),
      "yellow: lay the mesh here after the lower layers; numbers: assembly order (zip tooth 1, 2, "
      "3, … each swings in about its pivot)"};
  return LayoutSvg::render(text, plates_, items_, {bed_width_, bed_depth_, margin_});
}

nlohmann::json DesignPipeline::template_json() const {
  using nlohmann::json;
  const auto& t = *template_;
  json tj = {{"name", t.name()},
             {"pitch", t.pitch()},
             {"width", t.params().width},
             {"height", t.params().height},
             {"tolerance", t.tolerance()},
             {"peg_radius", round6(t.peg_radius())},
             {"socket_radius", round6(t.socket_radius())},
             {"pivot_offset", round6(t.pivot_offset())},
             {"open_angle_deg", round6(t.open_angle() * deg)},
             {"needs_support", t.needs_support()}};
  json slabs = json::array();
  for (const auto& s : t.slabs()) slabs.push_back({round6(s.w0), round6(s.w1)});
  tj["slabs"] = slabs;
  if (check_) {
    const auto& c = *check_;
    tj["check"] = {{"ok", c.ok()},
                   {"swing_max_penetration", round6(c.swing_max_penetration)},
                   {"hold_min_penetration", round6(c.hold_min_penetration)},
                   {"lock_min_penetration", round6(c.lock_min_penetration)},
                   {"retains", c.retains},
                   {"snap_interference", round6(c.snap_interference)},
                   {"threshold", c.threshold}};
  }
  return tj;
}

nlohmann::json DesignPipeline::frames_json() const {
  using nlohmann::json;
  json frames = json::array();
  for (const auto& tooth : chain_->teeth()) {
    const auto& f = tooth.frame;
    const FlatTooth& ft = flat_->teeth()[tooth.index];
    frames.push_back({{"tooth", tooth.index + 1},
                      {"chain", tooth.chain == 0 ? "A" : "B"},
                      {"s", round6(tooth.s)},
                      {"origin", vec(f.origin)},
                      {"pivot", vec(tooth.pivot)},
                      {"tangent", vec(f.tangent)},
                      {"normal", vec(f.normal)},
                      {"binormal", vec(f.binormal)},
                      {"theta_deg", round6(f.theta_deg)},
                      {"source", f.frenet ? (f.reversed ? "frenet-reversed" : "frenet") : "rmf"},
                      {"flat",
                       {{"pivot", {round6(ft.pivot.x), round6(ft.pivot.y)}},
                        {"angle_deg", round6(ft.angle * deg)}}}});
  }
  return frames;
}

nlohmann::json DesignPipeline::manifest() const {
  using nlohmann::json;
  json m;
  m["template"] = template_json();
  m["arc_length"] = round6(spline_->length());
  m["teeth"] = chain_->size();
  m["teeth_per_chain"] = {{"A", chain_->count_in_chain(0)}, {"B", chain_->count_in_chain(1)}};
  const auto cs = chain_->curvature_summary();
  m["curvature"] = {{"max", round6(cs.max_curvature)},
                    {"max_at", round6(cs.max_curvature_s)},
                    {"in_plane_max", round6(cs.max_in_plane)},
                    {"in_plane_max_at", round6(cs.max_in_plane_s)},
                    {"out_of_plane_max", round6(cs.max_out_of_plane)},
                    {"out_of_plane_max_at", round6(cs.max_out_of_plane_s)},
                    {"twist_max", round6(cs.max_twist)},
                    {"twist_max_at", round6(cs.max_twist_s)},
                    {"limit_in_plane", round6(limits_.in_plane)},
                    {"limit_out_of_plane", round6(limits_.out_of_plane)},
                    {"limit_twist", round6(limits_.twist)}};
  std::vector<int> plate_of(segments_.size(), 0);
  for (const auto& plate : plates_)
    for (const auto& placement : plate.placements) plate_of[placement.item] = plate.number;
  json segs = json::array();
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const auto& s = segments_[k];
    segs.push_back({{"number", s.number},
                    {"chain", s.chain == 0 ? "A" : "B"},
                    {"teeth", {s.first() + 1, s.last() + 1}},
                    {"tooth_count", s.teeth.size()},
                    {"plate", plate_of[k]},
                    {"halvings", s.halvings}});
  }
  m["segments"] = segs;
  m["frames"] = frames_json();
  m["assembly"] =
      "Print every plate; lay the mesh strips on the yellow areas when the print pauses. Zip the "
      "chains in tooth "
      "order: tooth n+1 snaps over the peg of tooth n at its open angle, then swings about that "
      "peg into place; "
      "segments join where their numbers continue.";
  return m;
}

nlohmann::json DesignPipeline::plate_manifest(const Plate& plate) const {
  nlohmann::json segments = nlohmann::json::array();
  Box2 box;
  for (const auto& placement : plate.placements) {
    segments.push_back(segments_[placement.item].number);
    box.add(placement.box);
  }
  return {{"number", plate.number},
          {"segments", segments},
          {"box",
           {{"min", {round6(box.min_x), round6(box.min_y)}},
            {"max", {round6(box.max_x), round6(box.max_y)}}}}};
}

std::string DesignPipeline::summary() const {
  const auto& t = *template_;
  const auto cs = chain_->curvature_summary();
  std::string out = fmt::format("{}: {} ({}), {:.1f} mm of curve\n", header_.source, header_.name,
                                t.name(), spline_->length());
  out += fmt::format(
      "  teeth: {} (chain A {}, chain B {}), pitch {} mm, width {} mm, height {} mm, tolerance {} "
      "mm\n",
      chain_->size(), chain_->count_in_chain(0), chain_->count_in_chain(1), t.pitch(),
      t.params().width, t.params().height, t.tolerance());
  out += fmt::format(
      "  curvature: max {:.4f} /mm at {:.1f} mm; in the zipper plane {:.4f} (limit {:.4f}), out of "
      "it "
      "{:.4f} (limit {:.4f}), twist {:.4f} rad/mm (limit {:.4f})\n",
      cs.max_curvature, cs.max_curvature_s, cs.max_in_plane, limits_.in_plane, cs.max_out_of_plane,
      limits_.out_of_plane, cs.max_twist, limits_.twist);
  if (check_) {
    std::string indented;
    for (char c : check_->summary())
      indented += c == '\n' ? std::string("\n  ") : std::string(1, c);
    out += "  template check: " + indented + "\n";
  }
  std::vector<int> plate_of(segments_.size(), 0);
  for (const auto& plate : plates_)
    for (const auto& placement : plate.placements) plate_of[placement.item] = plate.number;
  out += fmt::format("  {} segment{} on {} plate{} ({:.0f} × {:.0f} mm bed, {:g} mm margins):\n",
                     segments_.size(), segments_.size() == 1 ? "" : "s", plates_.size(),
                     plates_.size() == 1 ? "" : "s", bed_width_, bed_depth_, margin_);
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const auto& s = segments_[k];
    out += fmt::format("    S{:<3} chain {}  teeth {:>3}–{:<3} ({} teeth){}  plate {}\n", s.number,
                       s.chain == 0 ? "A" : "B", s.first() + 1, s.last() + 1, s.teeth.size(),
                       s.halvings ? fmt::format(", halved {}×", s.halvings) : "", plate_of[k]);
  }
  return out;
}

}  // namespace zipfab::geometry::structcurve
