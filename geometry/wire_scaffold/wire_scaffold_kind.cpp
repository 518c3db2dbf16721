#include "geometry/wire_scaffold/wire_scaffold_kind.hpp"

#include <fmt/format.h>

#include <memory>

#include "geometry/stl_writer.hpp"
#include "geometry/wire_scaffold/scaffold_pipeline.hpp"

namespace zipfab::geometry::wire_scaffold {

std::string WireScaffoldKind::description() const {
  return "wire scaffold: straight rods and printed connectors, analysed as a frame and refined "
         "until no node is above yield";
}

std::vector<std::string> WireScaffoldKind::body_keys() const {
  return {"input", "rods", "scaffold", "constraints", "analysis", "refine", "connectors"};
}

std::vector<std::string> WireScaffoldKind::set_keys() const {
  return {"rods.diameter_mm", "rods.material",     "scaffold.target_vertices",   "refine.max_iters",
          "refine.rank",      "connectors.coupon", "connectors.fit_clearance_mm"};
}

std::unique_ptr<DesignBody> WireScaffoldKind::parse(const DesignReader& reader,
                                                    const DesignHeader&) const {
  return std::make_unique<ScaffoldDesign>(ScaffoldDesign::parse(reader));
}

DesignBuild WireScaffoldKind::build(const DesignFile& design, const profiles::Settings& settings,
                                    const profiles::ProfileLoader& loader) const {
  auto pipeline = std::make_shared<const ScaffoldPipeline>(
      design.header(), design.body<ScaffoldDesign>(), settings, loader);
  DesignBuild build;
  for (const auto& plate : pipeline->plates()) {
    DesignPrint print;
    print.number = plate.number;
    print.settings = pipeline->print_settings();
    print.parts = [pipeline, &plate] { return pipeline->plate_parts(plate); };
    print.manifest = pipeline->plate_manifest(plate);
    build.prints.push_back(std::move(print));
  }
  const auto& model = pipeline->model();
  auto text = [&](std::string file, ArtifactRole role, std::string what,
                  std::function<std::string()> content) {
    build.artifacts.push_back(
        DesignArtifact::text(std::move(file), role, std::move(what), std::move(content)));
  };
  text("cutlist.csv", ArtifactRole::cut_list,
       fmt::format("{} straight rods of Ø {:g} mm {} to cut", model.rods.size(),
                   model.section.diameter_mm, pipeline->rod().name),
       [pipeline] { return pipeline->cut_list_csv(); });
  text("fea-report.json", ArtifactRole::report,
       "the frame analysis: the final scaffold in full, its solution and every refinement step",
       [pipeline] { return pipeline->fea_report().dump(2) + "\n"; });
  text("assembly.md", ArtifactRole::assembly_steps,
       "the rods in order from the ground, loop-closing rods last",
       [pipeline] { return pipeline->assembly_md(); });
  text("scaffold.svg", ArtifactRole::figure, "the scaffold from three sides, rods by stress",
       [pipeline] { return pipeline->scaffold_svg(); });
  text("labels.svg", ArtifactRole::labels, "one tag per rod, to print on paper at 100 %",
       [pipeline] { return pipeline->labels_svg(); });
  text("layout.svg", ArtifactRole::layout,
       fmt::format("where the parts lie on the {} plate(s)", pipeline->plates().size()),
       [pipeline] { return pipeline->layout_svg(); });
  for (std::size_t k = 0; k < pipeline->connectors().size(); ++k) {
    const int node = pipeline->specs()[k].node;
    build.artifacts.push_back({fmt::format("connector-{}.stl", node), ArtifactRole::model,
                               fmt::format("connector {} alone, as printed", node),
                               [pipeline, k](const std::filesystem::path& path) {
                                 StlWriter::write_binary(pipeline->connectors()[k], path.string());
                               }});
  }
  add_manifest_and_summary(build, *pipeline);
  return build;
}

}  // namespace zipfab::geometry::wire_scaffold
