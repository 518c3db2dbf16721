#include "tests/kinds/boxes/boxes_kind.hpp"

#include <fmt/format.h>

#include <map>

#include "geometry/artifacts/assembly_steps.hpp"
#include "geometry/artifacts/csv_table.hpp"
#include "geometry/artifacts/cut_sheet.hpp"
#include "geometry/artifacts/cut_sheet_dxf.hpp"
#include "geometry/artifacts/cut_sheet_svg.hpp"
#include "geometry/design_file.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/plate_packer.hpp"
#include "geometry/prism_builder.hpp"
#include "tests/kinds/boxes/boxes_design.hpp"

namespace zipfab::test {

namespace {

using namespace geometry;

Polygons2 footprint(const BoxSize& box) {
  return {poly::rectangle(0, 0, box.width, box.depth)};
}

// Prints: the boxes of each height packed onto plates of their own (a plate's parts must have
// the same layers), numbered in file order.
void add_prints(DesignBuild& build, const BoxesDesign& boxes, const profiles::Settings& settings,
                std::vector<int>& plate_of) {
  const BuildVolume volume = BuildVolume::from(settings);
  std::map<double, std::vector<int>> by_height;
  for (std::size_t k = 0; k < boxes.boxes.size(); ++k)
    by_height[boxes.boxes[k].height].push_back(static_cast<int>(k));
  for (const auto& [height, members] : by_height) {
    std::vector<PlateItem> items;
    for (int k : members)
      items.push_back({{{footprint(boxes.boxes[k]), {0, 0}, std::to_string(k + 1)}},
                       {},
                       fmt::format("box {}", k + 1),
                       0});
    for (const auto& plate : PlatePacker::pack(
             items, {volume.usable_width(), volume.usable_depth()}, volume.bed_margin, 5)) {
      DesignPrint print;
      print.number = static_cast<int>(build.prints.size()) + 1;
      print.settings = settings;
      std::vector<std::pair<BoxSize, Rigid2>> placed;
      nlohmann::json numbers = nlohmann::json::array();
      for (const auto& placement : plate.placements) {
        const int k = members[static_cast<std::size_t>(placement.item)];
        placed.push_back({boxes.boxes[k], placement.transform});
        numbers.push_back(k + 1);
        plate_of[k] = print.number;
      }
      const std::string stem = print.stem();
      print.parts = [placed, stem] {
        std::vector<TriangleMesh> parts;
        for (const auto& [box, transform] : placed) {
          TriangleMesh& mesh = parts.emplace_back(fmt::format("{} box", stem));
          PrismBuilder::add_flat(mesh, poly::transformed(footprint(box), transform), 0, box.height);
        }
        return parts;
      };
      print.manifest = {{"boxes", numbers}};
      build.prints.push_back(std::move(print));
    }
  }
}

// Laser: every footprint a numbered piece on the sheets, the sheets as DXF and SVG, and the
// steps that stack the cut pieces.
void add_sheets(DesignBuild& build, const BoxesDesign& boxes, const profiles::Settings& settings,
                const std::string& name, std::vector<int>& sheet_of) {
  std::vector<CutPiece> pieces;
  for (std::size_t k = 0; k < boxes.boxes.size(); ++k) {
    const BoxSize& box = boxes.boxes[k];
    pieces.push_back(
        {static_cast<int>(k) + 1, footprint(box), {}, {}, {box.width / 2, box.depth / 2}});
  }
  const auto sheets = CutSheet::lay_out(pieces, SheetStock::from(settings));
  AssemblySteps steps(name, "Cut the sheets; each piece carries its box's number.");
  for (const auto& sheet : sheets) {
    const std::string stem = fmt::format("sheet-{}", sheet.number);
    for (const auto& piece : sheet.pieces) sheet_of[piece.number - 1] = sheet.number;
    build.artifacts.push_back(
        DesignArtifact::text(stem + ".dxf", ArtifactRole::cut_sheet,
                             fmt::format("cut sheet {} of {}: {} pieces", sheet.number,
                                         sheets.size(), sheet.pieces.size()),
                             [sheet] { return CutSheetDxf::render(sheet); }));
    build.artifacts.push_back(
        DesignArtifact::text(stem + ".svg", ArtifactRole::cut_sheet,
                             fmt::format("cut sheet {} to look at", sheet.number),
                             [sheet, name] { return CutSheetSvg::render(sheet, name); }));
    steps.add({fmt::format("Cut sheet {}.", sheet.number),
               {},
               stem + ".svg",
               fmt::format("sheet {}", sheet.number)});
  }
  build.artifacts.push_back(DesignArtifact::text("assembly.md", ArtifactRole::assembly_steps,
                                                 "how to stack the pieces",
                                                 [steps] { return steps.render(); }));
}

}  // namespace

std::unique_ptr<DesignBody> BoxesKind::parse(const DesignReader& reader,
                                             const DesignHeader&) const {
  return std::make_unique<BoxesDesign>(BoxesDesign::parse(reader));
}

DesignBuild BoxesKind::build(const DesignFile& design, const profiles::Settings& settings,
                             const profiles::ProfileLoader&) const {
  const auto& boxes = design.body<BoxesDesign>();
  DesignBuild build;
  std::vector<int> placed_on(boxes.boxes.size(), 0);
  const bool laser = boxes.output == "laser";
  if (laser)
    add_sheets(build, boxes, settings, design.header().name, placed_on);
  else
    add_prints(build, boxes, settings, placed_on);
  CsvTable cut_list({"box", "width_mm", "depth_mm", "height_mm", laser ? "sheet" : "plate"});
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < boxes.boxes.size(); ++k) {
    const BoxSize& box = boxes.boxes[k];
    cut_list.add_row({std::to_string(k + 1), CsvTable::number(box.width, 2),
                      CsvTable::number(box.depth, 2), CsvTable::number(box.height, 2),
                      std::to_string(placed_on[k])});
    list.push_back({{"number", k + 1}, {"size", {box.width, box.depth, box.height}}});
  }
  build.artifacts.push_back(
      DesignArtifact::text("boxes.csv", ArtifactRole::cut_list,
                           fmt::format("the {} boxes and where each is", boxes.boxes.size()),
                           [table = std::move(cut_list)] { return table.render(); }));
  build.manifest = {{"boxes", list}, {"output", boxes.output}};
  build.summary = fmt::format("{}: {}: {} boxes, {} plate(s)\n", design.header().source,
                              design.header().name, boxes.boxes.size(), build.prints.size());
  return build;
}

}  // namespace zipfab::test
