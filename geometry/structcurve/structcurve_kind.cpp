#include "geometry/structcurve/structcurve_kind.hpp"

#include <fmt/format.h>

#include "geometry/design_file.hpp"
#include "geometry/stl_writer.hpp"
#include "geometry/structcurve/design_pipeline.hpp"

namespace zipfab::geometry::structcurve {

std::string StructCurveKind::description() const {
  return "StructCurve: two chains of interlocking teeth on a fabric mesh along a spline";
}

std::vector<std::string> StructCurveKind::body_keys() const {
  return {"spline", "template", "tooth", "tolerance"};
}

std::vector<std::string> StructCurveKind::set_keys() const {
  return {"tolerance", "template", "tooth.pitch", "tooth.width", "tooth.height"};
}

std::unique_ptr<DesignBody> StructCurveKind::parse(const DesignReader& reader,
                                                   const DesignHeader&) const {
  return std::make_unique<Design>(Design::parse(reader));
}

DesignBuild StructCurveKind::build(const DesignFile& design, const profiles::Settings& settings,
                                   const profiles::ProfileLoader&) const {
  auto pipeline =
      std::make_shared<const DesignPipeline>(design.header(), design.body<Design>(), settings);
  DesignBuild build;
  for (const auto& plate : pipeline->plates()) {
    DesignPrint print;
    print.number = plate.number;
    print.settings = settings;
    print.parts = [pipeline, &plate] { return pipeline->plate_parts(plate); };
    print.manifest = pipeline->plate_manifest(plate);
    build.prints.push_back(std::move(print));
  }
  build.artifacts.push_back({"assembled.stl", ArtifactRole::model,
                             fmt::format("the assembled {} ({} teeth), to look at",
                                         design.header().name, pipeline->chain().size()),
                             [pipeline](const std::filesystem::path& path) {
                               StlWriter::write_binary(pipeline->assembled_mesh(), path.string());
                             }});
  build.artifacts.push_back(DesignArtifact::text(
      "layout.svg", ArtifactRole::layout,
      fmt::format("where the segments lie on the {} plate(s) and where the mesh goes",
                  pipeline->plates().size()),
      [pipeline] { return pipeline->layout_svg(); }));
  add_manifest_and_summary(build, *pipeline);
  return build;
}

}  // namespace zipfab::geometry::structcurve
